// Quadrotor translational dynamics with rotor drag and altitude hold.
#include "ftimu/sim/vehicle.hpp"

#include <cmath>

#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {

Vehicle::Vehicle(const VehicleParams& p, const WindParams& w, double gravity, std::uint64_t seed)
    : p_(p), mean_wind_(w.mean), g_(gravity) {
  Rng rng(mix_seed(seed, kStreamFlight + 1));
  const double amp = std::max(0.0, w.gust) * std::sqrt(2.0 / kGustSines);
  for (auto& axis : gusts_) {
    for (Sine& s : axis) {
      s.amplitude = amp;
      s.omega = 2.0 * kPi * rng.uniform(0.05, 0.5);
      s.phase = rng.uniform(0.0, 2.0 * kPi);
    }
  }
}

Vec3 Vehicle::wind(double t) const {
  Vec3 w = mean_wind_;
  for (int i = 0; i < 2; ++i) {
    for (const Sine& s : gusts_[i]) w[i] += s.amplitude * std::sin(s.omega * t + s.phase);
  }
  return w;
}

Forces Vehicle::forces(double t, const VehicleState& s, const AttitudeState& a) const {
  Forces f;
  f.wind = wind(t);
  if (a.on_ground) {
    // Standing: the ground carries what the rotors do not, so the vehicle does not move
    // (v̇ = 0 in step()), and the specific force is gravity's reaction.
    f.thrust = g_ * a.rotor * a.rotor;  // thrust ∝ ω²
    f.specific_force = earth_to_body(a.q) * Vec3(0.0, 0.0, -g_);
    return f;
  }
  const Mat3 r = body_to_earth(a.q);
  const Vec3 v_air_b = r.transpose() * (s.velocity - f.wind);
  const Vec3 drag_b(-p_.drag * v_air_b.x(), -p_.drag * v_air_b.y(), 0.0);
  // Vertical row of v̇ = R(d − T e3) + g e3 set to the altitude-hold demand, solved for T.
  const double az_demand = -p_.altitude_kp * s.position.z() - p_.altitude_kd * s.velocity.z();
  const double r33 = r(2, 2);
  f.thrust = (g_ + r.row(2).dot(drag_b) - az_demand) / r33;
  f.specific_force = drag_b - f.thrust * Vec3::UnitZ();
  return f;
}

void Vehicle::step(const AttitudeProfile& profile, double t, double h, VehicleState& s) const {
  // State derivative (ṗ, v̇) for the RK4 stages; attitude is exact at each stage.
  auto deriv = [&](double tt, const VehicleState& x, const AttitudeState& a, Vec3& dp, Vec3& dv) {
    const Forces f = forces(tt, x, a);
    dp = x.velocity;
    dv = body_to_earth(a.q) * f.specific_force + g_ * Vec3::UnitZ();
  };
  const AttitudeState a0 = profile.evaluate(t);
  const AttitudeState am = profile.evaluate(t + 0.5 * h);
  const AttitudeState a1 = profile.evaluate(t + h);
  Vec3 k1p, k1v, k2p, k2v, k3p, k3v, k4p, k4v;
  deriv(t, s, a0, k1p, k1v);
  deriv(t + 0.5 * h, {s.position + 0.5 * h * k1p, s.velocity + 0.5 * h * k1v}, am, k2p, k2v);
  deriv(t + 0.5 * h, {s.position + 0.5 * h * k2p, s.velocity + 0.5 * h * k2v}, am, k3p, k3v);
  deriv(t + h, {s.position + h * k3p, s.velocity + h * k3v}, a1, k4p, k4v);
  s.position += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
  s.velocity += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

}  // namespace ftimu::sim
