// Each magnetometer's scale relative to the others (mag_scale.hpp): units with their
// own hard iron and scale on one rotating body. Seeded noise, injected time.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/mag_scale.hpp"

using namespace ftimu;

namespace {

constexpr double kRate = 100.0;  // Hz, a magnetometer's

// One unit: reading = scale · (field in body axes) + hard iron (its own unit).
struct Unit {
  double scale;
  Vec3 hard_iron;
};

// The earth field's direction in body axes of a body rocking in roll and pitch by up
// to `amplitude` rad and turning in yaw.
Vec3 field_in_body(double t, double amplitude) {
  const Quat q = Quat(Eigen::AngleAxisd(0.3 * t * (amplitude > 0.0), Vec3::UnitZ())) *
                 Quat(Eigen::AngleAxisd(amplitude * std::sin(2.0 * kPi * 0.4 * t), Vec3::UnitY())) *
                 Quat(Eigen::AngleAxisd(amplitude * std::sin(2.0 * kPi * 0.7 * t), Vec3::UnitX()));
  return q.conjugate() * Vec3(0.5, 0.0, 0.866);
}

struct Result {
  detail::MagScaleEstimator est;
  std::array<double, kMaxImus> norm{};
  // The largest difference of the compared readings' changes over the last 10 s.
  double worst_change_gap = 0.0;
};

Result fly(const std::array<Unit, 2>& units, double amplitude, double seconds) {
  Result r;
  const MagScaleConfig cfg;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  const auto reading = [&](int i, double t) {
    const Unit& u = units[static_cast<std::size_t>(i)];
    return Vec3(u.scale * field_in_body(t, amplitude) + u.hard_iron);
  };
  // The filters' |M_E|: the norm of the first reading, hard iron included.
  for (int i = 0; i < 2; ++i) r.norm[static_cast<std::size_t>(i)] = reading(i, 0.0).norm();
  const int n = static_cast<int>(seconds * kRate);
  std::array<Vec3, 2> start{Vec3::Zero(), Vec3::Zero()};
  for (int k = 0; k < n; ++k) {
    const double t = k / kRate;
    std::array<Vec3, kMaxImus> m{};
    for (int i = 0; i < 2; ++i)
      m[static_cast<std::size_t>(i)] = (reading(i, t) + Vec3(noise(rng), noise(rng), noise(rng))) /
                                       r.norm[static_cast<std::size_t>(i)];
    r.est.learn(m, r.norm, ImuSet::of(0) | ImuSet::of(1), 1.0 / kRate, cfg);
    if (k == n - static_cast<int>(10 * kRate))
      for (int i = 0; i < 2; ++i)
        start[static_cast<std::size_t>(i)] =
            reading(i, t) / (r.norm[static_cast<std::size_t>(i)] * r.est.gain(i));
    if (k > n - static_cast<int>(10 * kRate)) {
      const Vec3 c0 = reading(0, t) / (r.norm[0] * r.est.gain(0)) - start[0];
      const Vec3 c1 = reading(1, t) / (r.norm[1] * r.est.gain(1)) - start[1];
      r.worst_change_gap = std::max(r.worst_change_gap, (c0 - c1).norm());
    }
  }
  return r;
}

}  // namespace

TEST_CASE("mag scale: units of one scale whose hard iron differs are compared in one unit",
          "[mag_scale]") {
  // Norms 1.25 and 0.78 (the ANSFL straight flight's DOTs 1 and 2), scale 1 both: the
  // prior alone, without rotation, divides both by one norm.
  const std::array<Unit, 2> units{Unit{1.0, Vec3(-0.3, 0.0, 0.2)}, Unit{1.0, Vec3(0.1, 0.5, -0.6)}};
  const Result still = fly(units, 0.0, 5.0);
  INFO("norms " << still.norm[0] << ", " << still.norm[1]);
  REQUIRE(still.norm[0] / still.norm[1] > 1.3);
  CHECK(still.norm[0] * still.est.gain(0) ==
        Approx(still.norm[1] * still.est.gain(1)).epsilon(1e-3));  // the noise's reach
  // In flight the compared changes agree (over their norms alone they part by 40 %).
  const Result moving = fly(units, 0.5, 60.0);
  CHECK(moving.worst_change_gap < 0.02);
}

TEST_CASE("mag scale: a scale that the norms hide is learned from the rotation", "[mag_scale]") {
  // Scales 1 and 1.3; unit 2's hard iron brings its norm to about unit 1's, so the prior
  // says one scale and only the way the readings change tells.
  const std::array<Unit, 2> units{Unit{1.0, Vec3::Zero()}, Unit{1.3, Vec3(-0.15, 0.0, -0.26)}};
  const Result still = fly(units, 0.0, 5.0);
  REQUIRE(std::abs(still.norm[0] / still.norm[1] - 1.0) < 0.05);
  const Result r = fly(units, 0.5, 120.0);
  const double learned = r.norm[1] * r.est.gain(1) / (r.norm[0] * r.est.gain(0));
  INFO("learned scale ratio " << learned);
  CHECK(learned == Approx(1.3).epsilon(0.03));
  CHECK(r.worst_change_gap < 0.03);
}

TEST_CASE("mag scale: units that read in different units keep their own norms", "[mag_scale]") {
  // µT beside gauss: norms 100 apart, no hard iron can explain that.
  const std::array<Unit, 2> units{Unit{48.0, Vec3::Zero()}, Unit{0.48, Vec3::Zero()}};
  const Result still = fly(units, 0.0, 5.0);
  CHECK(still.est.gain(0) == Approx(1.0).epsilon(0.01));  // the noise's reach
  CHECK(still.est.gain(1) == Approx(1.0).epsilon(0.01));
  const Result moving = fly(units, 0.5, 60.0);
  CHECK(moving.worst_change_gap < 0.02);
  CHECK(moving.est.gain(0) == Approx(1.0).epsilon(0.02));
}
