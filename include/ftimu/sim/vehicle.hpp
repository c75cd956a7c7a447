// Translational motion of a quadrotor whose attitude is given (profile.hpp).
//
// Model (per unit mass, NED): v̇ = R(q)·(d_B − T·e3) + g·e3, with rotor drag
// d_B = −k·diag(1, 1, 0)·R(q)ᵀ·(v − w): the linear "induced drag" of rotors moving
// edgewise through the air (Mahony, Kumar, Corke, IEEE RAM 2012), in body x/y
// only. The collective thrust T is what an altitude-hold loop commands: it is
// solved exactly each instant so that the vertical acceleration equals a PD law
// on altitude, so a banked vehicle climbs neither up nor down and a tilted one
// accelerates horizontally as a real one does. The accelerometer's truth is the
// specific force f_B = d_B − T·e3.
#pragma once

#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/sim/profile.hpp"

namespace ftimu::sim {

struct VehicleParams {
  // 1/s. Rotor-drag coefficient per unit mass; 0.3–0.6 1/s were identified for
  // 0.5–1.5 kg quadrotors (Faessler, Franchi, Scaramuzza, IEEE RA-L 2018).
  double drag = 0.4;
  // Altitude hold as a critically damped PD (ω = 2 rad/s): kp = ω², kd = 2ω.
  double altitude_kp = 4.0;  // 1/s²
  double altitude_kd = 4.0;  // 1/s
};

// Wind: mean plus gusts made of a few sinusoids per horizontal axis (smooth, so
// the RK4 integration of the motion stays accurate), periods 2–20 s.
struct WindParams {
  Vec3 mean = Vec3::Zero();  // m/s, NED
  double gust = -1.0;        // m/s rms per horizontal axis; < 0: the profile's default
};

struct VehicleState {
  Vec3 position = Vec3::Zero();  // m, NED, from the start point
  Vec3 velocity = Vec3::Zero();  // m/s, NED
};

// What the rigid body gives the sensors at one instant.
struct Forces {
  Vec3 specific_force = Vec3::Zero();  // m/s², body FRD (what an ideal accelerometer reads)
  double thrust = 0.0;                 // m/s² (collective thrust per unit mass)
  Vec3 wind = Vec3::Zero();            // m/s, NED
};

class Vehicle {
 public:
  Vehicle(const VehicleParams& p, const WindParams& w, double gravity, std::uint64_t seed);
  // Forces at time t for the state s and attitude a.
  Forces forces(double t, const VehicleState& s, const AttitudeState& a) const;
  // Advances `s` from t to t + h (RK4, attitude evaluated exactly at the stages).
  void step(const AttitudeProfile& profile, double t, double h, VehicleState& s) const;
  Vec3 wind(double t) const;

 private:
  static constexpr int kGustSines = 3;
  struct Sine {
    double amplitude = 0.0, omega = 0.0, phase = 0.0;
  };
  VehicleParams p_;
  Vec3 mean_wind_;
  double g_;
  Sine gusts_[2][kGustSines]{};
};

}  // namespace ftimu::sim
