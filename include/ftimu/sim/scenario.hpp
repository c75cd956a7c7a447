// A simulation scenario: everything that decides the output files. With the same
// Scenario (seed included) the simulator produces the same samples bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/sim/fault.hpp"
#include "ftimu/sim/imu_model.hpp"
#include "ftimu/sim/profile.hpp"
#include "ftimu/sim/vehicle.hpp"

namespace ftimu::sim {

inline constexpr int kMaxImus = 3;

// Where each unit sits on the airframe (body axes, m, from the centre of mass): a unit
// off the centre reads the rotation's terms ω̇ × r + ω × (ω × r) on top of the specific
// force. On the ANSFL Phantom (four Xsens DOTs, ../shared/data/ansfl-mimu) two pairs
// of units sit 0.10 m apart along y (lever_arm.hpp); on a flight controller with
// several IMUs on one board they are centimetres apart. Default: all at the centre.
struct LayoutParams {
  std::array<Vec3, kMaxImus> position{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

// Each unit's own clock (issue 18, item 8): real units of one vehicle sample at
// different rates (a 200 Hz board beside a 250 Hz one, a 1 kHz flight controller beside
// a 100 Hz USB IMU), not in phase, and their stamps carry a constant offset (one
// driver's latency against another's) and jitter (USB scheduling). The flight runs at
// the scenario's rate; a unit samples on every (rate / clock.rate)-th step from its
// phase on, so clock.rate must divide the scenario's rate. Per unit, Vec3 index = unit.
// Default: every unit at the scenario's rate, in phase, exact stamps.
struct ClockParams {
  Vec3 rate = Vec3::Zero();   // Hz; 0: the scenario's rate
  Vec3 phase = Vec3::Zero();  // s: the first sample's time (rounded down to a flight step)
  Vec3 offset =
      Vec3::Zero();  // s, >= 0: added to every stamp (relative offsets: give the other unit +x)
  Vec3 jitter = Vec3::Zero();  // s rms of each stamp's noise (kept below 0.4 of the unit's period)
};

struct Scenario {
  std::uint64_t seed = 1;
  int imus = 2;         // 2 or 3 (1 allowed for tests of a single filter)
  double rate = 200.0;  // Hz: the flight's steps, and every unit's rate unless `clock` says

  double duration = -1.0;  // s; < 0: the profile's nominal duration
  ProfileSpec profile;
  EarthParams earth;
  VehicleParams vehicle;
  WindParams wind;
  VibrationParams vibration;
  LayoutParams layout;
  ClockParams clock;
  ImuParams imu;  // the same part on every unit; the units differ by their draws
  std::vector<FaultSpec> faults;
};

// Replaces the "profile default" markers (negative duration, jitter, gust) by
// the profile's values, so that the echoed scenario states every number.
Scenario resolve(Scenario s);

// A problem with one field, `path` as in YAML: "imu.accel_lpf", "faults[1].value".
struct ScenarioIssue {
  std::string path;
  std::string message;
};
// Checks ranges and consistency (of a resolved or unresolved scenario).
std::vector<ScenarioIssue> validate(const Scenario& s);

// One numeric parameter, for the YAML reader and writer and for validation: the
// single list of names, units and ranges. `count` is 1 (double) or 3 (Vec3).
struct ParamField {
  const char* name;
  double* value;
  int count;
  double min, max;
  const char* unit;
};
std::vector<ParamField> earth_fields(EarthParams& p);
std::vector<ParamField> vehicle_fields(VehicleParams& p);
std::vector<ParamField> vibration_fields(VibrationParams& p);
std::vector<ParamField> imu_fields(ImuParams& p);
std::vector<ParamField> layout_fields(LayoutParams& p);
std::vector<ParamField> clock_fields(ClockParams& p);
// Unit u's sample rate (clock.rate, or the scenario's), Hz.
double unit_rate(const Scenario& s, int unit);

}  // namespace ftimu::sim
