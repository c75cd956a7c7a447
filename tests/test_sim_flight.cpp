// Flight truth: attitude/rate consistency, specific force, determinism, timing.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "ftimu/sim/flight.hpp"

using namespace ftimu;
using namespace ftimu::sim;

namespace {

Quat rk4_step(const Quat& q, const Vec3& w0, const Vec3& wm, const Vec3& w1, double h) {
  auto f = [](const Quat& x, const Vec3& w) {
    const Quat d = x * Quat(0.0, w.x(), w.y(), w.z());
    return Eigen::Vector4d(0.5 * d.w(), 0.5 * d.x(), 0.5 * d.y(), 0.5 * d.z());
  };
  auto add = [](const Quat& x, const Eigen::Vector4d& d, double s) {
    return Quat(x.w() + s * d[0], x.x() + s * d[1], x.y() + s * d[2], x.z() + s * d[3]);
  };
  const Eigen::Vector4d k1 = f(q, w0);
  const Eigen::Vector4d k2 = f(add(q, k1, 0.5 * h), wm);
  const Eigen::Vector4d k3 = f(add(q, k2, 0.5 * h), wm);
  const Eigen::Vector4d k4 = f(add(q, k3, h), w1);
  return add(q, k1 + 2.0 * k2 + 2.0 * k3 + k4, h / 6.0).normalized();
}

Scenario quiet_scenario() {
  // Attitude and forces only: no jitter, no wind.
  Scenario s;
  s.imus = 1;
  s.profile.jitter_deg = 0.0;
  s.wind.gust = 0.0;
  return s;
}

}  // namespace

TEST_CASE(
    "sim flight: integrating the truth body rates reproduces the truth attitude to 1e-6 rad over "
    "60 s",
    "[sim][flight]") {
  for (ProfileKind kind : {ProfileKind::paper, ProfileKind::aggressive, ProfileKind::hover}) {
    Scenario s;
    s.imus = 1;
    s.seed = 7;
    s.profile.kind = kind;
    s.rate = 1000.0;
    s.duration = 60.0;
    Flight flight(s);
    std::vector<Quat> q;
    std::vector<Vec3> w;
    FlightStep step;
    while (flight.next(step)) {
      q.push_back(step.truth.q);
      w.push_back(step.truth.rates);
    }
    REQUIRE(q.size() == 60001);
    // RK4 over two sample periods, the middle sample as the midpoint stage.
    Quat qi = q[0];
    double worst = 0.0;
    for (std::size_t k = 0; k + 2 < q.size(); k += 2) {
      qi = rk4_step(qi, w[k], w[k + 1], w[k + 2], 2e-3);
      worst = std::max(worst, angle_between(qi, q[k + 2]));
    }
    INFO("profile " << to_string(kind));
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("sim flight: truth euler angles and quaternion describe the same attitude",
          "[sim][flight]") {
  Scenario s;
  s.profile.kind = ProfileKind::aggressive;
  Flight flight(s);
  FlightStep step;
  double worst = 0.0;
  while (flight.next(step)) {
    const Vec3& e = step.truth.euler;
    worst = std::max(worst, angle_between(quat_from_euler_zyx(e.x(), e.y(), e.z()), step.truth.q));
    REQUIRE(std::abs(step.truth.q.norm() - 1.0) < 1e-12);
  }
  CHECK(worst < 1e-9);
}

TEST_CASE("sim flight: at rest and level the specific force is (0, 0, -g)", "[sim][flight]") {
  Scenario s = quiet_scenario();
  s.profile.kind = ProfileKind::hover;
  s.duration = 10.0;
  Flight flight(s);
  FlightStep step;
  while (flight.next(step)) {
    REQUIRE((step.truth.specific_force - Vec3(0, 0, -kStandardGravity)).norm() < 1e-12);
    REQUIRE(step.truth.velocity.norm() < 1e-12);
  }
}

TEST_CASE("sim flight: built-in flights stand still on the ground, spool up, then take off",
          "[sim][flight]") {
  Scenario s;
  s.imus = 1;
  s.seed = 3;
  s.profile.kind = ProfileKind::paper;
  const Scenario r = resolve(s);
  REQUIRE(r.profile.ground_time == 5.0);
  CHECK(r.duration == 45.0);  // the profile's 40 s in the air after it
  Flight flight(s);
  FlightStep step;
  double first_airborne_jitter = -1.0;
  while (flight.next(step)) {
    const double t = ns_to_seconds(step.truth.t_ns);
    if (t < 4.0) {
      // Motors off: no motion, no rotor, gravity's reaction only.
      REQUIRE(step.truth.rates.norm() == 0.0);
      REQUIRE(step.truth.rotor_hz == 0.0);
      REQUIRE((step.truth.specific_force - Vec3(0, 0, -kStandardGravity)).norm() < 1e-12);
      REQUIRE(step.truth.velocity.norm() == 0.0);
    } else if (t < 5.0) {
      // Spool-up on the ground: the rotors turn, the vehicle does not move yet.
      REQUIRE(step.truth.rates.norm() == 0.0);
      REQUIRE(step.truth.velocity.norm() == 0.0);
    } else if (first_airborne_jitter < 0.0) {
      first_airborne_jitter = step.truth.rates.norm();
    }
    if (step.truth.t_ns == 4'500'000'000)
      CHECK(step.truth.rotor_hz == Approx(0.5 * s.vibration.rotor_hz));
    if (step.truth.t_ns == 5'000'000'000)
      CHECK(step.truth.rotor_hz == Approx(s.vibration.rotor_hz).epsilon(0.01));
    if (step.truth.t_ns == 5'500'000'000)
      CHECK(step.truth.rates.norm() > 0.0);  // the jitter grows in
  }
  // The jitter's weight starts at zero with zero slope: no step in the rates.
  CHECK(first_airborne_jitter < 1e-6);
}

TEST_CASE("sim flight: ground_time 0 starts in the air as before", "[sim][flight]") {
  Scenario s;
  s.imus = 1;
  s.seed = 3;
  s.profile.ground_time = 0.0;
  Flight flight(s);
  FlightStep step;
  REQUIRE(flight.next(step));
  CHECK(step.truth.rotor_hz == Approx(s.vibration.rotor_hz).epsilon(0.05));
  CHECK(step.truth.rates.norm() > 0.0);  // jitter from the first sample
  CHECK(resolve(s).duration == 40.0);
}

TEST_CASE(
    "sim flight: a tilted vehicle accelerates horizontally and the accelerometer sees thrust, not "
    "-g",
    "[sim][flight]") {
  Scenario s = quiet_scenario();
  s.profile.kind = ProfileKind::setpoints;
  s.profile.setpoints = {{0.0, 0.0, 0.0, 0.0, {}, {}, {}}, {2.0, 0.0, -20.0, 0.0, {}, {}, {}}};
  s.duration = 3.0;
  s.vehicle.drag = 0.0;
  const double th = 20.0 * kDegToRad;
  {
    // Without drag, nose down 20° holding altitude: thrust exactly g/cos θ.
    Flight flight(s);
    FlightStep step;
    while (flight.next(step)) {
    }
    CHECK(step.truth.velocity.x() > 1.0);
    CHECK(std::abs(step.truth.position.z()) < 1e-9);
    CHECK(step.truth.specific_force.x() == Approx(0.0).margin(1e-12));
    CHECK(-step.truth.specific_force.z() == Approx(kStandardGravity / std::cos(th)).epsilon(1e-9));
  }
  {
    // With rotor drag: a force against the motion in body x, whose vertical part
    // (nose down) carries some weight, so less thrust.
    s.vehicle.drag = 0.4;
    Flight flight(s);
    FlightStep step;
    while (flight.next(step)) {
    }
    const Vec3 v_b = earth_to_body(step.truth.q) * step.truth.velocity;
    CHECK(step.truth.specific_force.x() == Approx(-0.4 * v_b.x()).epsilon(1e-12));
    CHECK(-step.truth.specific_force.z() < kStandardGravity / std::cos(th));
    const Vec3 a_e = body_to_earth(step.truth.q) * step.truth.specific_force;
    CHECK(a_e.z() + kStandardGravity == Approx(0.0).margin(0.05));  // altitude held
  }
}

TEST_CASE("sim flight: in a steady banked turn the specific force equals the analytic value",
          "[sim][flight]") {
  // Roll φ = 30°, yaw rate Ω = 45°/s, rotor drag k, altitude held. In the turning
  // frame the velocity u is constant: Ω×u = horizontal forces, which gives
  // u_y = g tanφ k/(Ω²+k²), u_x = Ω g tanφ/(Ω²+k²); thrust T = g/cosφ − k sinφ u_y;
  // f_B = (−k u_x, −k cosφ u_y, −T).
  Scenario s = quiet_scenario();
  s.vehicle.drag = 0.5;
  s.profile.kind = ProfileKind::setpoints;
  const double omega_deg = 45.0;
  s.profile.setpoints = {{0.0, 0.0, 0.0, 0.0, {}, {}, {}},
                         {2.0, 30.0, 0.0, 45.0, {}, {}, omega_deg},
                         {200.0, 30.0, 0.0, 45.0 + 198.0 * omega_deg, {}, {}, omega_deg}};
  s.duration = 80.0;
  Flight flight(s);
  FlightStep step;
  while (flight.next(step)) {
  }
  const double g = kStandardGravity, k = 0.5, phi = 30.0 * kDegToRad;
  const double om = omega_deg * kDegToRad;
  const double uy = g * std::tan(phi) * k / (om * om + k * k);
  const double ux = om * g * std::tan(phi) / (om * om + k * k);
  const Vec3 expected(-k * ux, -k * std::cos(phi) * uy,
                      -(g / std::cos(phi) - k * std::sin(phi) * uy));
  INFO("f_B = " << step.truth.specific_force.transpose() << ", analytic " << expected.transpose());
  CHECK((step.truth.specific_force - expected).norm() < 1e-6);
  CHECK(step.truth.rates.z() == Approx(om * std::cos(phi)).epsilon(1e-9));
}

TEST_CASE("sim flight: the same seed gives identical samples and another seed different ones",
          "[sim][flight]") {
  Scenario s;
  s.imus = 3;
  s.profile.kind = ProfileKind::aggressive;
  s.duration = 20.0;
  s.faults.push_back(parse_fault("imu=1,sensor=accel,axis=z,type=noise,t=3,value=4"));
  Flight a(s), b(s);
  s.seed = 2;
  Flight c(s);
  FlightStep sa, sb, sc;
  bool any_different = false;
  while (a.next(sa)) {
    REQUIRE(b.next(sb));
    REQUIRE(c.next(sc));
    for (int u = 0; u < 3; ++u) {
      const auto& x = *sa.imu[static_cast<std::size_t>(u)];
      const auto& y = *sb.imu[static_cast<std::size_t>(u)];
      REQUIRE(x.t_ns == y.t_ns);
      REQUIRE(x.accel == y.accel);
      REQUIRE(x.gyro == y.gyro);
      REQUIRE(x.mag == y.mag);
      if (x.gyro != sc.imu[static_cast<std::size_t>(u)]->gyro) any_different = true;
    }
  }
  CHECK(any_different);
  // reset() replays the same flight.
  a.reset();
  b.reset();
  REQUIRE(a.next(sa));
  REQUIRE(b.next(sb));
  CHECK(sa.imu[0]->accel == sb.imu[0]->accel);
}

TEST_CASE("sim flight: sample times are k/rate for any rate and the flight ends at its duration",
          "[sim][flight]") {
  Scenario s;
  s.rate = 333.0;
  s.duration = 3.0;
  Flight f(s);
  FlightStep step;
  std::int64_t k = 0;
  while (f.next(step)) {
    REQUIRE(step.truth.t_ns == std::llround(static_cast<double>(k) * 1e9 / 333.0));
    REQUIRE(step.imu[0]->t_ns == step.truth.t_ns);
    REQUIRE(!step.imu[2].has_value());  // only 2 units in this scenario
    ++k;
  }
  CHECK(k == 1000);  // 0 .. 2.9970 s, and 3.0 s is sample 999
}

TEST_CASE("sim flight: an invalid scenario is refused with every problem named", "[sim][flight]") {
  Scenario s;
  s.imus = 4;
  s.rate = 0.0;
  try {
    Flight f(s);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    CHECK(msg.find("imus") != std::string::npos);
    CHECK(msg.find("rate") != std::string::npos);
  }
}

TEST_CASE("sim flight: a unit off the centre of mass reads the rotation's terms (layout)",
          "[sim][flight]") {
  // Two error-free units, the second 0.2 m forward and 0.1 m right: in a steady turn
  // (ω̇ = 0) they differ by the centripetal term ω × (ω × r) alone.
  Scenario s = quiet_scenario();
  s.imus = 2;
  s.vibration.accel_1p = s.vibration.accel_2p = Vec3::Zero();
  s.vibration.gyro_1p = s.vibration.gyro_2p = Vec3::Zero();
  ImuParams& p = s.imu;
  p.accel_noise_density = p.accel_bias_sigma = p.accel_bias_walk = 0.0;
  p.accel_scale_sigma = p.accel_cross_sigma = p.mounting_sigma = 0.0;
  p.accel_lsb = 0.0;
  s.layout.position[1] = Vec3(0.2, 0.1, 0.0);
  s.profile.kind = ProfileKind::setpoints;
  s.profile.setpoints = {{0.0, 0.0, 0.0, 0.0, {}, {}, {}},
                         {2.0, 30.0, 0.0, 90.0, {}, {}, 90.0},
                         {200.0, 30.0, 0.0, 90.0 + 198.0 * 90.0, {}, {}, 90.0}};
  s.duration = 20.0;
  Flight flight(s);
  FlightStep step;
  while (flight.next(step)) {
  }
  REQUIRE(step.imu[0].has_value());
  REQUIRE(step.imu[1].has_value());
  const Vec3 w = step.truth.rates, r = s.layout.position[1];
  const Vec3 expected = w.cross(w.cross(r));
  const Vec3 got = step.imu[1]->accel - step.imu[0]->accel;
  INFO("difference " << got.transpose() << ", centripetal " << expected.transpose());
  CHECK(expected.norm() > 0.3);
  CHECK((got - expected).norm() < 1e-6);
}
