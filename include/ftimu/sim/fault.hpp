// Fault injection (paper section V, plus what real IMUs and links do).
//
// Faults act on the unit's output sample, after noise, saturation and
// quantisation, as the paper injected them into recorded data. Each fault owns its
// RNG (stream kStreamFault + index), so a fault changes only the samples and axes
// it names: the same seed without the fault gives the same numbers everywhere else.
//
// Units (docs/CONVENTIONS.md): accelerometer in g, gyroscope in rad/s, magnetometer in
// units of |M_E|; drift slopes per second. Active for t_start ≤ t < t_end.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/sensor.hpp"
#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {

enum class FaultAxis { x, y, z, all };
enum class FaultType {
  bias,      // B(t_f, A): + value
  drift,     // D(t_f, S): + value·(t − t_f)
  sawtooth,  // + value·((t − t_f) mod period): a drift that resets
  zero,      // Z(t_f): the axis reads 0
  frozen,    // F(t_f): the axis holds its value at t_f
  noise,     // white-noise σ multiplied by `value` (≥ 1)
  spikes,    // ± value at random samples, `rate` per second on average
  dropout,   // missing rows: each with `probability`, or `duration` s every `period` s
  stall,     // no rows at all
};

// A fault's sensor is the core's Sensor (sensor.hpp, named by to_string), the
// one the automata name, so that an injected fault and its detection say the same.
const char* to_string(FaultAxis a);
const char* to_string(FaultType t);
// "accel, gyro, mag or link": the errors of a bad `sensor`, from sensor.hpp's table.
std::string sensor_choices_text();
std::optional<FaultAxis> fault_axis_from_string(std::string_view s);
std::optional<FaultType> fault_type_from_string(std::string_view s);
// dropout and stall act on the whole row (sensor `link`, no axis).
bool is_link_fault(FaultType t);

struct FaultSpec {
  int imu = 1;  // 1-based
  Sensor sensor = Sensor::kAccel;
  FaultAxis axis = FaultAxis::x;
  FaultType type = FaultType::bias;
  double t_start = 0.0;                                    // s (t_f)
  double t_end = std::numeric_limits<double>::infinity();  // s, fault clears here
  double value = 0.0;        // bias A, drift slope S, noise multiplier, spike amplitude
  double period = 0.0;       // s: sawtooth reset period; dropout period
  double rate = 0.0;         // 1/s: spikes
  double probability = 0.0;  // dropout probability per row
  double duration = 0.0;     // s: dropout length in each period
};

// A problem with a field of a fault (key name as in YAML and the CLI).
struct FieldIssue {
  std::string key;
  std::string message;
};
std::vector<FieldIssue> validate_fault(const FaultSpec& f, int imu_count);

// "imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74" (the CLI's --fault). Keys as in
// YAML; throws std::invalid_argument naming the bad key.
FaultSpec parse_fault(std::string_view text);
std::string format_fault(const FaultSpec& f);

// Applies the faults of one unit to its samples, in the order listed.
class FaultInjector {
 public:
  // `faults`: the scenario's faults (those of other units are ignored). `unit`:
  // 0-based. Physical scales turn paper units into the sample's units.
  FaultInjector(const std::vector<FaultSpec>& faults, int unit, std::uint64_t seed, double gravity,
                double field_norm, double rate_hz, double accel_sigma, double gyro_sigma,
                double mag_sigma);
  // Applies the faults; false if the row is missing (dropout or stall).
  bool apply(ImuSample& s);
  bool empty() const { return active_.empty(); }

 private:
  struct Active {
    FaultSpec spec;
    std::int64_t start_ns, end_ns, period_ns;
    double scale;  // paper unit → sample unit
    double sigma;  // nominal per-sample σ of the sensor
    Rng rng;
    bool captured = false;
    Vec3 held = Vec3::Zero();
  };
  std::vector<Active> active_;
  double spike_probability_scale_;  // 1 / rate_hz
  Vec3 last_mag_ = Vec3::Zero();    // last magnetometer sample before faults (for frozen)
};

}  // namespace ftimu::sim
