// The flight: truth from the profile and the vehicle, samples from the unit models.
#include "ftimu/sim/flight.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {
namespace {

Scenario checked(const Scenario& in) {
  Scenario s = resolve(in);
  auto issues = validate(s);
  if (issues.empty()) {
    // The analytic curves may overshoot between user setpoints with large rates:
    // check the tilt over the whole flight, where altitude hold stays possible.
    AttitudeProfile p(s.profile, s.seed);
    for (double t = 0.0; t <= s.duration; t += 0.01) {
      const AttitudeState a = p.evaluate(t);
      if (std::abs(a.euler.x()) > 80.0 * kDegToRad || std::abs(a.euler.y()) > 80.0 * kDegToRad) {
        issues.push_back({"profile", "roll or pitch exceeds 80 deg at t = " + std::to_string(t) +
                                         " s (between setpoints)"});
        break;
      }
    }
  }
  if (!issues.empty()) {
    std::string msg = "invalid scenario:";
    for (const auto& e : issues) msg += "\n  " + e.path + ": " + e.message;
    throw std::invalid_argument(msg);
  }
  return s;
}

}  // namespace

Flight::Flight(const Scenario& scenario)
    : scenario_(checked(scenario)),
      profile_(scenario_.profile, scenario_.seed),
      vehicle_(scenario_.vehicle, scenario_.wind, scenario_.earth.gravity, scenario_.seed),
      field_ned_(earth_field_ned(scenario_.earth)) {
  build();
}

void Flight::build() {
  const Scenario& s = scenario_;
  imus_.clear();
  faults_.clear();
  clocks_.clear();
  imus_.reserve(static_cast<std::size_t>(s.imus));
  faults_.reserve(static_cast<std::size_t>(s.imus));
  clocks_.reserve(static_cast<std::size_t>(s.imus));
  for (int u = 0; u < s.imus; ++u) {
    const double rate = unit_rate(u);
    imus_.emplace_back(s.imu, s.vibration, rate,
                       mix_seed(s.seed, kStreamImu + static_cast<std::uint64_t>(u)));
    const ImuModel& m = imus_.back();
    faults_.emplace_back(s.faults, u, s.seed, s.earth.gravity, s.earth.field, rate, m.accel_sigma(),
                         m.gyro_sigma(), m.mag_sigma());
    UnitClock c;
    c.divider = std::max<std::int64_t>(1, std::llround(s.rate / rate));
    c.first_step = static_cast<std::int64_t>(std::floor(s.clock.phase[u] * s.rate + 1e-9));
    c.offset_ns = std::llround(s.clock.offset[u] * 1e9);
    c.jitter_ns = s.clock.jitter[u] * 1e9;
    c.max_jitter_ns = 0.4e9 / rate;  // stamps stay in order
    c.rng.seed(mix_seed(s.seed, kStreamClock + static_cast<std::uint64_t>(u)));
    clocks_.push_back(c);
  }
  has_lever_arm_ = false;
  for (int u = 0; u < s.imus; ++u)
    has_lever_arm_ = has_lever_arm_ || !s.layout.position[static_cast<std::size_t>(u)].isZero();
  state_ = VehicleState{};
  rotor_phase_ = 0.0;
  last_rotor_hz_ = 0.0;
  k_ = 0;
  count_ = static_cast<std::int64_t>(std::floor(s.duration * s.rate + 1e-9)) + 1;
}

void Flight::reset() {
  build();
}

std::int64_t Flight::time_ns(std::int64_t k) const {
  return std::llround(static_cast<double>(k) * 1e9 / scenario_.rate);
}

bool Flight::next(FlightStep& out) {
  if (k_ >= count_) return false;
  const std::int64_t t_ns = time_ns(k_);
  const double t = ns_to_seconds(t_ns);
  const double g = scenario_.earth.gravity;
  const AttitudeState a = profile_.evaluate(t);
  const Forces f = vehicle_.forces(t, state_, a);

  // Rotor speed ω ∝ √T; the 1P phase is the integral of its frequency (trapezoid
  // over one period: the frequency changes slowly against the sample rate).
  const double rotor_hz = scenario_.vibration.rotor_hz * std::sqrt(std::max(f.thrust, 0.0) / g);
  if (k_ > 0) {
    const double dt = ns_to_seconds(t_ns - time_ns(k_ - 1));
    rotor_phase_ = std::fmod(rotor_phase_ + kPi * (rotor_hz + last_rotor_hz_) * dt, 2.0 * kPi);
  }
  last_rotor_hz_ = rotor_hz;

  TruthState& tr = out.truth;
  tr.t_ns = t_ns;
  tr.q = a.q;
  tr.rates = a.rates;
  tr.euler = euler_zyx(a.q);
  tr.specific_force = f.specific_force;
  tr.field_body = earth_to_body(a.q) * field_ned_;
  tr.position = state_.position;
  tr.velocity = state_.velocity;
  tr.thrust = f.thrust;
  tr.rotor_hz = rotor_hz;

  SensorTruth in;
  in.t_ns = t_ns;
  in.rates = a.rates;
  in.specific_force = f.specific_force;
  in.field_body = tr.field_body;
  // Motor current ∝ thrust^1.5 (ideal rotor power ∝ T^1.5 at constant voltage).
  in.current = std::pow(std::max(f.thrust, 0.0) / g, 1.5);
  const VibrationState vib{rotor_phase_, rotor_hz, f.thrust / g};

  // The angular acceleration for the lever arms: the profile is analytic, so a central
  // difference over 0.1 ms is exact to round-off at any sample rate.
  Vec3 rate_dot = Vec3::Zero();
  if (has_lever_arm_) {
    constexpr double h = 1e-4;
    rate_dot = (profile_.evaluate(t + h).rates - profile_.evaluate(std::max(t - h, 0.0)).rates) /
               (t + h - std::max(t - h, 0.0));
  }
  for (std::size_t u = 0; u < out.imu.size(); ++u) {
    if (u >= imus_.size()) {
      out.imu[u].reset();
      continue;
    }
    UnitClock& clock = clocks_[u];
    if (k_ < clock.first_step || (k_ - clock.first_step) % clock.divider != 0) {
      out.imu[u].reset();  // not this unit's sample time
      continue;
    }
    ImuSample s;
    SensorTruth at_unit = in;
    const Vec3& r = scenario_.layout.position[u];
    at_unit.specific_force += rate_dot.cross(r) + a.rates.cross(a.rates.cross(r));
    imus_[u].sample(at_unit, vib, s);
    if (faults_[u].apply(s)) {
      // The stamp the unit's driver gives it: the sample's time, late by the offset,
      // with jitter (drawn only where there is jitter: same seed, same other draws).
      double noise = 0.0;
      if (clock.jitter_ns > 0.0)
        noise = std::clamp(clock.jitter_ns * clock.rng.normal(), -clock.max_jitter_ns,
                           clock.max_jitter_ns);
      s.t_ns = std::max<std::int64_t>(0, s.t_ns + clock.offset_ns + std::llround(noise));
      out.imu[u] = s;
    } else {
      out.imu[u].reset();
    }
  }

  const double h = ns_to_seconds(time_ns(k_ + 1) - t_ns);
  vehicle_.step(profile_, t, h, state_);
  ++k_;
  return true;
}

}  // namespace ftimu::sim
