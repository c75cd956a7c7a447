// Flight profiles: the truth attitude as smooth, analytic functions of time.
//
// Why analytic: the attitude is defined by Euler angles (ZYX) that are quintic
// Hermite curves through knots, plus a small sum of sinusoids ("jitter", the
// pilot's and the controller's corrections). Their time derivatives are exact,
// so the body rates follow from the Euler kinematics without any integration
// error, and integrating the rates reproduces the attitude to round-off.
// The translational motion then follows from thrust and attitude (vehicle.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu::sim {

// One knot of one Euler angle: value (rad) and rate (rad/s) at time t (s).
// The angular acceleration is zero at every knot, so curves are C² everywhere.
struct Knot {
  double t = 0.0;
  double value = 0.0;
  double rate = 0.0;
};

// A C² curve through knots; before the first and after the last knot it goes on
// at the knot's rate (straight line), so a profile may end turning.
class AxisCurve {
 public:
  AxisCurve() = default;
  explicit AxisCurve(std::vector<Knot> knots);  // knots sorted by strictly increasing t
  // Value and first derivative at t.
  void evaluate(double t, double& value, double& rate) const;
  const std::vector<Knot>& knots() const { return knots_; }

 private:
  std::vector<Knot> knots_;
};

// A user setpoint (YAML `profile.setpoints`): degrees and degrees per second, as
// people write them. An angle left out has no knot at that time (its curve runs
// through smoothly); a rate left out is zero where its angle is given.
struct Setpoint {
  double t = 0.0;
  std::optional<double> roll, pitch, yaw;                 // deg
  std::optional<double> roll_rate, pitch_rate, yaw_rate;  // deg/s
};

enum class ProfileKind { paper, aggressive, hover, setpoints };
const char* to_string(ProfileKind k);
std::optional<ProfileKind> profile_kind_from_string(const std::string& s);

struct ProfileSpec {
  ProfileKind kind = ProfileKind::paper;
  double jitter_deg = -1.0;  // rms of the attitude jitter per axis, deg; < 0: the profile's default
  // s standing still on the ground before take-off, motors off but for the last
  // kSpoolUpTime; the profile's curves start at take-off. < 0: the profile's default.
  double ground_time = -1.0;
  std::vector<Setpoint> setpoints;  // kind == setpoints only
};

// Rotor spool-up on the ground before take-off, s (or the whole ground time if shorter).
inline constexpr double kSpoolUpTime = 1.0;
// After a take-off from the ground the jitter grows in smoothly over this time, s.
inline constexpr double kJitterRampTime = 2.0;

// Nominal duration and defaults of a profile (resolved into the scenario).
double profile_default_duration(const ProfileSpec& p);  // s, airborne part (after ground_time)
double profile_default_ground_time(ProfileKind k);      // s
double profile_default_jitter(ProfileKind k);           // deg rms
double profile_default_gust(ProfileKind k);             // m/s rms

// The truth attitude at one instant.
struct AttitudeState {
  Quat q = Quat::Identity();  // body to NED
  Vec3 rates = Vec3::Zero();  // body rates p, q, r, rad/s
  Vec3 euler = Vec3::Zero();  // roll, pitch, yaw (yaw not wrapped), rad
  bool on_ground = false;     // standing before take-off: the ground carries the weight
  double rotor = 1.0;         // rotor speed relative to hover while on the ground (0: off)
};

class AttitudeProfile {
 public:
  // `seed` draws the jitter's frequencies and phases (its own stream).
  AttitudeProfile(const ProfileSpec& spec, std::uint64_t seed);
  AttitudeState evaluate(double t) const;  // t from the start, ground time included
  double ground_time() const { return ground_time_; }
  // The knots of roll, pitch, yaw (for tests and plots).
  const AxisCurve& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }

 private:
  struct Sine {
    double amplitude = 0.0;  // rad
    double omega = 0.0;      // rad/s
    double phase = 0.0;      // rad
  };
  static constexpr int kSines = 3;
  double ground_time_ = 0.0;
  std::array<AxisCurve, 3> axes_;
  std::array<std::array<Sine, kSines>, 3> jitter_{};
};

// The knots of the built-in profiles (rad, rad/s), one list per Euler axis.
std::array<std::vector<Knot>, 3> builtin_knots(ProfileKind k);
// Knots from user setpoints (deg → rad).
std::array<std::vector<Knot>, 3> setpoint_knots(const std::vector<Setpoint>& sp);

}  // namespace ftimu::sim
