// Built-in profiles and the quintic Hermite curves they are made of.
#include "ftimu/sim/profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {
namespace {

constexpr double kDeg = kPi / 180.0;

// Knot in degrees (the profiles below are written the way a pilot thinks).
Knot kd(double t, double deg, double deg_per_s = 0.0) {
  return {t, deg * kDeg, deg_per_s * kDeg};
}

}  // namespace

AxisCurve::AxisCurve(std::vector<Knot> knots) : knots_(std::move(knots)) {
  for (std::size_t i = 1; i < knots_.size(); ++i) {
    if (!(knots_[i].t > knots_[i - 1].t)) throw std::invalid_argument("knot times must increase");
  }
}

void AxisCurve::evaluate(double t, double& value, double& rate) const {
  if (knots_.empty()) {
    value = 0.0;
    rate = 0.0;
    return;
  }
  if (t <= knots_.front().t || knots_.size() == 1) {
    const Knot& k = t <= knots_.front().t ? knots_.front() : knots_.back();
    value = k.value + k.rate * (t - k.t);
    rate = k.rate;
    return;
  }
  if (t >= knots_.back().t) {
    const Knot& k = knots_.back();
    value = k.value + k.rate * (t - k.t);
    rate = k.rate;
    return;
  }
  // Binary search: profiles have tens of knots at most, but keep it O(log n).
  std::size_t lo = 0, hi = knots_.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (knots_[mid].t <= t ? lo : hi) = mid;
  }
  const Knot& a = knots_[lo];
  const Knot& b = knots_[hi];
  const double h = b.t - a.t;
  const double s = (t - a.t) / h;
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  // Quintic Hermite basis with zero second derivative at both ends (C² joins).
  const double h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
  const double h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
  const double h4 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
  const double h5 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
  const double d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
  const double d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
  const double d5 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
  const double m0 = a.rate * h, m1 = b.rate * h;
  value = a.value * h0 + m0 * h1 + b.value * h4 + m1 * h5;
  rate = ((a.value - b.value) * d0 + m0 * d1 + m1 * d5) / h;
}

const char* to_string(ProfileKind k) {
  switch (k) {
    case ProfileKind::paper:
      return "paper";
    case ProfileKind::aggressive:
      return "aggressive";
    case ProfileKind::hover:
      return "hover";
    case ProfileKind::setpoints:
      return "setpoints";
  }
  return "?";
}

std::optional<ProfileKind> profile_kind_from_string(const std::string& s) {
  for (ProfileKind k :
       {ProfileKind::paper, ProfileKind::aggressive, ProfileKind::hover, ProfileKind::setpoints}) {
    if (s == to_string(k)) return k;
  }
  return std::nullopt;
}

double profile_default_duration(const ProfileSpec& p) {
  switch (p.kind) {
    case ProfileKind::paper:
      return 40.0;
    case ProfileKind::aggressive:
      return 60.0;
    case ProfileKind::hover:
      return 120.0;
    case ProfileKind::setpoints:
      // One second of hover after the last setpoint.
      return p.setpoints.empty() ? 10.0 : p.setpoints.back().t + 1.0;
  }
  return 40.0;
}

// Built-in flights start as real ones do, standing still with motors off: an autopilot
// calibrates its gyros then and arms only at rest (ArduPilot at boot, PX4 when disarmed).
// A user's setpoint profile starts in the air unless asked, as it always did.
double profile_default_ground_time(ProfileKind k) {
  return k == ProfileKind::setpoints ? 0.0 : 5.0;
}

// Jitter and gusts: the paper's flights were flown by a pilot outdoors, so even
// "hover" is never perfectly still; a user's setpoint profile gets none unless asked.
double profile_default_jitter(ProfileKind k) {
  switch (k) {
    case ProfileKind::paper:
      return 0.3;
    case ProfileKind::aggressive:
      return 0.5;
    case ProfileKind::hover:
      return 1.0;
    case ProfileKind::setpoints:
      return 0.0;
  }
  return 0.0;
}

double profile_default_gust(ProfileKind k) {
  switch (k) {
    case ProfileKind::paper:
      return 0.5;
    case ProfileKind::aggressive:
      return 0.5;
    case ProfileKind::hover:
      return 1.0;
    case ProfileKind::setpoints:
      return 0.0;
  }
  return 0.0;
}

std::array<std::vector<Knot>, 3> builtin_knots(ProfileKind k) {
  std::array<std::vector<Knot>, 3> r;  // roll, pitch, yaw
  switch (k) {
    case ProfileKind::paper:
      // Three sequential manoeuvres with hover between (paper, section V):
      // a ±20° roll doublet, a ±15° pitch doublet, a 90° yaw turn and back.
      r[0] = {kd(0, 0), kd(5, 0), kd(7, 20), kd(9, -20), kd(11, 0)};
      r[1] = {kd(0, 0), kd(15, 0), kd(17, 15), kd(19, -15), kd(21, 0)};
      r[2] = {kd(0, 0), kd(25, 0), kd(29, 90), kd(33, 0)};
      break;
    case ProfileKind::aggressive:
      // Overlapping roll/pitch/yaw doublets up to 40° and ~100°/s, a sustained
      // 30° banked turn at 45°/s for 15 s (22–37 s), then a fast combined manoeuvre.
      r[0] = {kd(0, 0),  kd(3, 0),    kd(4.5, 35),  kd(6, -35), kd(7.5, 30),
              kd(9, 0),  kd(20, 0),   kd(22, 30),   kd(37, 30), kd(39, 0),
              kd(45, 0), kd(46, -40), kd(47.5, 40), kd(49, 0)};
      r[1] = {kd(0, 0),      kd(4, 0),   kd(5.5, -30), kd(7, 25), kd(8.5, 0),
              kd(12, 0),     kd(13, 20), kd(14, -20),  kd(15, 0), kd(45.5, 0),
              kd(46.5, -35), kd(48, 30), kd(49.5, 0)};
      r[2] = {kd(0, 0),       kd(5, 0),        kd(7, 60),   kd(9, -30),  kd(11, 0),   kd(20, 0),
              kd(22, 45, 45), kd(37, 720, 45), kd(39, 765), kd(45, 765), kd(47, 675), kd(49, 765)};
      break;
    case ProfileKind::hover:
      r[0] = {kd(0, 0)};
      r[1] = {kd(0, 0)};
      r[2] = {kd(0, 0)};
      break;
    case ProfileKind::setpoints:
      break;
  }
  return r;
}

std::array<std::vector<Knot>, 3> setpoint_knots(const std::vector<Setpoint>& sp) {
  std::array<std::vector<Knot>, 3> axes;
  for (const Setpoint& s : sp) {
    const std::optional<double>* angle[3] = {&s.roll, &s.pitch, &s.yaw};
    const std::optional<double>* rate[3] = {&s.roll_rate, &s.pitch_rate, &s.yaw_rate};
    for (std::size_t i = 0; i < 3; ++i) {
      if (angle[i]->has_value()) axes[i].push_back(kd(s.t, **angle[i], rate[i]->value_or(0.0)));
    }
  }
  return axes;
}

AttitudeProfile::AttitudeProfile(const ProfileSpec& spec, std::uint64_t seed)
    : ground_time_(std::max(0.0, spec.ground_time < 0.0 ? profile_default_ground_time(spec.kind)
                                                        : spec.ground_time)) {
  auto knots = spec.kind == ProfileKind::setpoints ? setpoint_knots(spec.setpoints)
                                                   : builtin_knots(spec.kind);
  for (std::size_t i = 0; i < 3; ++i) axes_[i] = AxisCurve(std::move(knots[i]));
  const double jitter =
      (spec.jitter_deg < 0.0 ? profile_default_jitter(spec.kind) : spec.jitter_deg) * kDeg;
  Rng rng(mix_seed(seed, kStreamFlight));
  // Three sines per axis of equal power; rms of their sum is `jitter`. Periods
  // 0.7–10 s: slow enough that they are corrections, not vibration.
  const double amp = jitter * std::sqrt(2.0 / kSines);
  for (auto& axis : jitter_) {
    for (Sine& s : axis) {
      s.amplitude = amp;
      s.omega = 2.0 * kPi * rng.uniform(0.1, 1.5);
      s.phase = rng.uniform(0.0, 2.0 * kPi);
    }
  }
}

namespace {
// 0 → 1 over [0, 1] with zero slope at both ends (C¹), and its derivative.
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
double smoothstep_rate(double x) {
  return x <= 0.0 || x >= 1.0 ? 0.0 : 6.0 * x * (1.0 - x);
}
}  // namespace

AttitudeState AttitudeProfile::evaluate(double t) const {
  AttitudeState a;
  const bool on_ground = t < ground_time_;
  // Time since take-off; on the ground the attitude is the curves' at take-off, still.
  const double tau = on_ground ? 0.0 : t - ground_time_;
  // The jitter (pilot and controller corrections) grows in after a take-off from the
  // ground, its weight w(τ) and ẇ entering the rates, so attitude and rates stay smooth.
  double w = 1.0, w_rate = 0.0;
  if (ground_time_ > 0.0) {
    w = on_ground ? 0.0 : smoothstep(tau / kJitterRampTime);
    w_rate = on_ground ? 0.0 : smoothstep_rate(tau / kJitterRampTime) / kJitterRampTime;
  }
  double e[3], ed[3];
  for (std::size_t i = 0; i < 3; ++i) {
    axes_[i].evaluate(tau, e[i], ed[i]);
    if (on_ground) ed[i] = 0.0;
    for (const Sine& s : jitter_[i]) {
      const double arg = s.omega * tau + s.phase;
      e[i] += w * s.amplitude * std::sin(arg);
      ed[i] += w * s.amplitude * s.omega * std::cos(arg) + w_rate * s.amplitude * std::sin(arg);
    }
  }
  if (on_ground) {
    a.on_ground = true;
    const double spool = std::min(kSpoolUpTime, ground_time_);
    a.rotor = smoothstep((t - (ground_time_ - spool)) / spool);
  }
  a.euler = Vec3(e[0], e[1], e[2]);
  a.q = quat_from_euler_zyx(e[0], e[1], e[2]);
  // ZYX Euler kinematics: ω_B = [φ̇ − ψ̇ sθ; θ̇ cφ + ψ̇ sφ cθ; −θ̇ sφ + ψ̇ cφ cθ].
  const double sphi = std::sin(e[0]), cphi = std::cos(e[0]);
  const double sth = std::sin(e[1]), cth = std::cos(e[1]);
  a.rates = Vec3(ed[0] - ed[2] * sth, ed[1] * cphi + ed[2] * sphi * cth,
                 -ed[1] * sphi + ed[2] * cphi * cth);
  return a;
}

}  // namespace ftimu::sim
