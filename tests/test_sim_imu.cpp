// IMU error models: noise level, quantisation, per-unit draws, vibration, magnetometer.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "ftimu/sim/flight.hpp"

using namespace ftimu;
using namespace ftimu::sim;

namespace {

// A level hover with every error source off; tests switch on the one they examine.
Scenario ideal() {
  Scenario s;
  s.imus = 1;
  s.profile.kind = ProfileKind::hover;
  s.profile.jitter_deg = 0.0;
  s.profile.ground_time = 0.0;  // in the air from the first sample: rotors at hover
  s.wind.gust = 0.0;
  s.duration = 20.0;
  ImuParams& p = s.imu;
  p.accel_noise_density = p.accel_bias_sigma = p.accel_bias_walk = 0.0;
  p.accel_scale_sigma = p.accel_cross_sigma = p.accel_lsb = 0.0;
  p.gyro_noise_density = p.gyro_bias_sigma = p.gyro_bias_walk = 0.0;
  p.gyro_scale_sigma = p.gyro_cross_sigma = p.gyro_lsb = 0.0;
  p.mag_noise = p.mag_lsb = p.mag_scale_sigma = p.mag_cross_sigma = 0.0;
  p.mag_hard_iron_sigma = p.mag_motor = p.mounting_sigma = 0.0;
  s.vibration.accel_1p = s.vibration.accel_2p = Vec3::Zero();
  s.vibration.gyro_1p = s.vibration.gyro_2p = Vec3::Zero();
  return s;
}

std::vector<ImuSample> samples(const Scenario& s, int unit = 0) {
  Flight f(s);
  FlightStep step;
  std::vector<ImuSample> out;
  while (f.next(step)) out.push_back(*step.imu[static_cast<std::size_t>(unit)]);
  return out;
}

double stddev(const std::vector<double>& v) {
  double m = 0.0, q = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) q += (x - m) * (x - m);
  return std::sqrt(q / static_cast<double>(v.size() - 1));
}

}  // namespace

TEST_CASE("sim imu: an ideal unit reads the truth: -g level at rest, zero rates, the earth field",
          "[sim][imu]") {
  const Scenario s = ideal();
  const Vec3 field = earth_field_ned(s.earth);
  CHECK(field.norm() == Approx(48.0));
  CHECK(std::atan2(field.z(), field.x()) == Approx(60.0 * kDegToRad));
  for (const ImuSample& x : samples(s)) {
    REQUIRE((x.accel - Vec3(0, 0, -kStandardGravity)).norm() < 1e-12);
    REQUIRE(x.gyro.norm() < 1e-15);
    if (x.mag_valid) REQUIRE((x.mag - field).norm() < 1e-12);
  }
}

TEST_CASE("sim imu: white noise has the sigma of the noise density over the low-pass bandwidth",
          "[sim][imu]") {
  Scenario s = ideal();
  s.imu.gyro_noise_density = ImuParams{}.gyro_noise_density;
  s.imu.accel_noise_density = ImuParams{}.accel_noise_density;
  s.duration = 100.0;
  std::vector<double> gx, az;
  for (const ImuSample& x : samples(s)) {
    gx.push_back(x.gyro.x());
    az.push_back(x.accel.z());
  }
  const double g_expected = s.imu.gyro_noise_density * std::sqrt(lpf_noise_bandwidth(41.0));
  const double a_expected = s.imu.accel_noise_density * std::sqrt(lpf_noise_bandwidth(44.8));
  CHECK(stddev(gx) == Approx(g_expected).epsilon(0.03));
  CHECK(stddev(az) == Approx(a_expected).epsilon(0.03));
  // MPU-9250 at 41 Hz: 0.01 °/s/√Hz · √45.5 Hz ≈ 0.067 °/s.
  CHECK(g_expected / kDegToRad == Approx(0.0675).epsilon(0.02));
}

TEST_CASE("sim imu: outputs are quantised to the converter step and saturate at full scale",
          "[sim][imu]") {
  Scenario s;  // default errors, paper profile
  s.duration = 10.0;
  const ImuParams p;
  for (const ImuSample& x : samples(s)) {
    for (int i = 0; i < 3; ++i) {
      const double ga = x.gyro[i] / p.gyro_lsb, aa = x.accel[i] / p.accel_lsb;
      REQUIRE(std::abs(ga - std::round(ga)) < 1e-6);
      REQUIRE(std::abs(aa - std::round(aa)) < 1e-6);
      if (x.mag_valid)
        REQUIRE(std::abs(x.mag[i] / p.mag_lsb - std::round(x.mag[i] / p.mag_lsb)) < 1e-6);
    }
  }
  Scenario sat = ideal();
  sat.imu.accel_range = 10.0;  // banked 30°: thrust g/cos 30° = 11.3 m/s² saturates
  sat.profile.kind = ProfileKind::setpoints;
  sat.profile.setpoints = {{0.0, 30.0, 0.0, 0.0, {}, {}, {}}};
  sat.vehicle.drag = 0.0;
  CHECK(samples(sat)[10].accel.z() == -10.0);
}

TEST_CASE(
    "sim imu: each unit draws its own errors from the seed, independent of the number of units",
    "[sim][imu]") {
  Scenario s2;
  s2.imus = 2;
  Scenario s3 = s2;
  s3.imus = 3;
  Flight f2(s2), f3(s3);
  CHECK(f2.imu_model(0).gyro_bias() == f3.imu_model(0).gyro_bias());
  CHECK(f2.imu_model(1).accel_matrix() == f3.imu_model(1).accel_matrix());
  CHECK(f3.imu_model(0).gyro_bias() != f3.imu_model(1).gyro_bias());
  CHECK(f3.imu_model(1).gyro_bias() != f3.imu_model(2).gyro_bias());
  // Within the datasheet's tolerance (±5 °/s ZRO, ±3 % scale, ±2 % cross-axis + mounting).
  for (int u = 0; u < 3; ++u) {
    CHECK(f3.imu_model(u).gyro_bias().cwiseAbs().maxCoeff() < 5.0 * kDegToRad * 1.5);
    const Mat3 m = f3.imu_model(u).accel_matrix();
    CHECK((m - Mat3::Identity()).cwiseAbs().maxCoeff() < 0.05);
    CHECK((m - Mat3::Identity()).norm() > 0.0);
  }
}

TEST_CASE("sim imu: rotor vibration follows thrust and is attenuated by each unit's low-pass",
          "[sim][imu]") {
  Scenario s = ideal();
  s.vibration.accel_1p = Vec3(0, 0, 3.0);
  s.rate = 10000.0;  // sample the analogue signal densely
  s.duration = 1.0;
  double peak = 0.0;
  int crossings = 0;
  double last = 0.0;
  for (const ImuSample& x : samples(s)) {
    const double v = x.accel.z() + kStandardGravity;
    peak = std::max(peak, std::abs(v));
    if (last < 0.0 && v >= 0.0) ++crossings;
    last = v;
  }
  // Hover: 1P = 120 Hz; 2nd-order Butterworth at 44.8 Hz passes 1/√(1 + (120/44.8)⁴).
  const double x = 120.0 / 44.8;
  CHECK(peak == Approx(3.0 / std::sqrt(1.0 + x * x * x * x)).epsilon(1e-3));
  CHECK(std::abs(crossings - 120) <= 1);

  // Banked 30° and holding altitude: thrust g/cos φ, rotor speed √(T/g) faster,
  // amplitude ∝ T (before the low-pass).
  Scenario b = s;
  b.profile.kind = ProfileKind::setpoints;
  b.profile.setpoints = {{0.0, 30.0, 0.0, 0.0, {}, {}, {}}};
  b.vehicle.drag = 0.0;
  Flight f(b);
  FlightStep step;
  f.next(step);
  CHECK(step.truth.rotor_hz == Approx(120.0 / std::sqrt(std::cos(30.0 * kDegToRad))));
}

TEST_CASE("sim imu: the magnetometer samples at its own rate and carries hard iron and motor field",
          "[sim][imu]") {
  Scenario s = ideal();
  const auto clean = samples(s);
  int valid = 0;
  for (std::size_t k = 0; k < clean.size(); ++k) {
    REQUIRE(clean[k].mag_valid == (k % 2 == 0));  // 100 Hz in 200 Hz rows
    valid += clean[k].mag_valid;
  }
  CHECK(valid == 2001);
  s.imu.mag_hard_iron_sigma = 1.0;
  s.imu.mag_motor = 2.0;
  const auto dirty = samples(s);
  const Vec3 offset = dirty[0].mag - clean[0].mag;
  // Hover current: hard iron plus the 2 µT motor field, constant while hovering.
  CHECK(offset.norm() > 0.1);
  CHECK((dirty[1000].mag - clean[1000].mag - offset).norm() < 1e-9);
}

TEST_CASE("sim imu: gyro bias wanders as a random walk of the stated density", "[sim][imu]") {
  Scenario s = ideal();
  s.imu.gyro_bias_walk = 1e-3;
  s.duration = 100.0;
  // Over many seeds, Var(b(T) − b(0)) = σ²·T.
  std::vector<double> ends;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    s.seed = seed;
    s.duration = 25.0;
    const auto x = samples(s);
    ends.push_back(x.back().gyro.x() - x.front().gyro.x());
  }
  CHECK(stddev(ends) == Approx(1e-3 * std::sqrt(25.0)).epsilon(0.25));
}
