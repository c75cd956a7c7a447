// A simulated flight as a live source: one FlightStep per step of the scenario's
// rate; each unit samples on its own clock (ClockParams: by default every step). Pure: no files, no
// threads, no clocks; every allocation happens in the constructor.
//
//   ftimu::sim::Flight flight(scenario);
//   ftimu::sim::FlightStep step;
//   while (flight.next(step)) {
//     for (int i = 0; i < flight.imu_count(); ++i)
//       if (step.imu[i]) use(*step.imu[i]);   // empty: dropout or stalled link
//   }
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/sim/fault.hpp"
#include "ftimu/sim/imu_model.hpp"
#include "ftimu/sim/profile.hpp"
#include "ftimu/sim/rng.hpp"
#include "ftimu/sim/scenario.hpp"
#include "ftimu/sim/vehicle.hpp"

namespace ftimu::sim {

struct TruthState {
  std::int64_t t_ns = 0;
  Quat q = Quat::Identity();           // body to NED
  Vec3 rates = Vec3::Zero();           // p, q, r, rad/s
  Vec3 euler = Vec3::Zero();           // roll, pitch, yaw of q (yaw wrapped to (−π, π]), rad
  Vec3 specific_force = Vec3::Zero();  // m/s², body: what an ideal accelerometer reads
  Vec3 field_body = Vec3::Zero();      // µT, body: the earth field an ideal magnetometer reads
  Vec3 position = Vec3::Zero();        // m, NED
  Vec3 velocity = Vec3::Zero();        // m/s, NED
  double thrust = 0.0;                 // m/s², collective thrust per unit mass
  double rotor_hz = 0.0;               // 1P rotor frequency
};

struct FlightStep {
  TruthState truth;
  std::array<std::optional<ImuSample>, kMaxImus> imu;  // [0, imu_count); empty: no row
};

class Flight {
 public:
  // Throws std::invalid_argument listing every problem of an invalid scenario.
  explicit Flight(const Scenario& scenario);
  // The next step; false after the last one (t = duration).
  bool next(FlightStep& out);
  // Back to t = 0 with the same draws (same seed: same samples again).
  void reset();

  const Scenario& scenario() const { return scenario_; }  // resolved
  int imu_count() const { return scenario_.imus; }
  std::int64_t sample_count() const { return count_; }
  std::int64_t index() const { return k_; }
  const AttitudeProfile& profile() const { return profile_; }
  const ImuModel& imu_model(int unit) const { return imus_[static_cast<std::size_t>(unit)]; }
  double unit_rate(int unit) const { return sim::unit_rate(scenario_, unit); }  // Hz
  // Time of sample k, ns (exact for any rate: k·10⁹/rate rounded once).
  std::int64_t time_ns(std::int64_t k) const;

 private:
  void build();

  Scenario scenario_;
  AttitudeProfile profile_;
  Vehicle vehicle_;
  Vec3 field_ned_;
  std::vector<ImuModel> imus_;
  std::vector<FaultInjector> faults_;
  VehicleState state_;
  double rotor_phase_ = 0.0;
  double last_rotor_hz_ = 0.0;
  bool has_lever_arm_ = false;  // some unit off the centre of mass (layout)
  struct UnitClock {
    std::int64_t divider = 1;     // flight steps per sample
    std::int64_t first_step = 0;  // the step of its first sample
    std::int64_t offset_ns = 0;
    double jitter_ns = 0.0;  // rms
    double max_jitter_ns = 0.0;
    Rng rng;
  };
  std::vector<UnitClock> clocks_;
  std::int64_t k_ = 0;
  std::int64_t count_ = 0;
};

}  // namespace ftimu::sim
