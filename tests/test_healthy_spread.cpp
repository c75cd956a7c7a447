// The learned healthy spread (healthy_spread.hpp): per-axis σ learned as a running
// mean then an exponential memory, and the weights and scales that lift a
// threshold above it. Seeded noise, injected time steps.
#include <catch2/catch.hpp>

#include <random>

#include "ftimu/core/fdir/healthy_spread.hpp"

using namespace ftimu;
using detail::HealthySpread;

namespace {

constexpr double kDt = 1.0 / 120.0;  // s: the ANSFL DOTs' rate

HealthySpread learn_noise(const Vec3& sigma, double seconds, unsigned seed, double tau = 20.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  HealthySpread s;
  for (double t = 0.0; t < seconds; t += kDt)
    s.learn(Vec3(sigma.x() * n(rng), sigma.y() * n(rng), sigma.z() * n(rng)), kDt, tau);
  return s;
}

}  // namespace

TEST_CASE("healthy spread: per-axis sigma of white noise is learned within a few percent",
          "[spread]") {
  const HealthySpread s = learn_noise({0.05, 0.2, 4.0}, 60.0, 11);
  CHECK(s.sigma().x() == Approx(0.05).epsilon(0.06));
  CHECK(s.sigma().y() == Approx(0.2).epsilon(0.06));
  CHECK(s.sigma().z() == Approx(4.0).epsilon(0.06));
  CHECK(s.age == Approx(60.0).margin(kDt));
}

TEST_CASE("healthy spread: the first seconds count fully, as a running mean", "[spread]") {
  // Two seconds of a 20 s memory: an exponential memory alone would still be at ~10 %
  // of the true mean square; the running mean is there at once.
  const HealthySpread s = learn_noise({1.0, 1.0, 1.0}, 2.0, 12);
  CHECK(s.sigma().x() == Approx(1.0).epsilon(0.15));
  CHECK(s.sigma().z() == Approx(1.0).epsilon(0.15));
}

TEST_CASE("healthy spread: past its memory, an older level is forgotten", "[spread]") {
  HealthySpread s = learn_noise({3.0, 3.0, 3.0}, 30.0, 13, 5.0);
  std::mt19937 rng(14);
  std::normal_distribution<double> n(0.0, 0.5);
  for (double t = 0.0; t < 40.0; t += kDt) s.learn(Vec3(n(rng), n(rng), n(rng)), kDt, 5.0);
  CHECK(s.sigma().x() == Approx(0.5).epsilon(0.15));
}

TEST_CASE("healthy spread: non-finite samples and empty steps teach nothing", "[spread]") {
  HealthySpread s = learn_noise({1.0, 1.0, 1.0}, 5.0, 15);
  const HealthySpread before = s;
  s.learn(Vec3(std::nan(""), 0.0, 0.0), kDt, 20.0);
  s.learn(Vec3(1e3, 1e3, 1e3), 0.0, 20.0);
  CHECK(s.mean_square == before.mean_square);
  CHECK(s.age == before.age);
}

TEST_CASE(
    "healthy spread: a quiet axis keeps the configured threshold, a noisy one is weighed down",
    "[spread]") {
  HealthySpread s;
  s.mean_square = Vec3(0.01 * 0.01, 0.1 * 0.1, 1.0);  // σ = 0.01, 0.1, 1
  const Vec3 w = detail::spread_weights(s, 0.6, 5.0);
  CHECK(w.x() == 1.0);                // 5 σ = 0.05 < 0.6: judged as configured
  CHECK(w.y() == 1.0);                // 5 σ = 0.5 < 0.6
  CHECK(w.z() == Approx(0.6 / 5.0));  // 5 σ = 5: a difference counts beyond 5 σ only
  // Nothing learned: the thresholds as configured.
  CHECK(detail::spread_weights(HealthySpread{}, 0.6, 5.0) == Vec3::Ones());
}

TEST_CASE("healthy spread: with a clamp, a sudden large difference is learned only slowly",
          "[spread]") {
  // 30 s of 0.01 noise (memory full), then 1 s of a difference 100 σ large (a fault
  // while the IMUs are still judged to agree): unclamped, one second of it lifts σ
  // twentyfold; clamped at 5 σ, the mean square grows at most by e^((5² − 1)·t/τ), σ by
  // e^(0.6) = 1.82 in this second.
  HealthySpread free = learn_noise({0.01, 0.01, 0.01}, 30.0, 16);
  HealthySpread clamped = free;
  const double before = free.sigma().x();
  for (double t = 0.0; t < 1.0; t += kDt) {
    free.learn(Vec3(1.0, 0.0, 0.0), kDt, 20.0);
    clamped.learn(Vec3(1.0, 0.0, 0.0), kDt, 20.0, 5.0);
  }
  CHECK(free.sigma().x() > 20.0 * before);
  CHECK(clamped.sigma().x() > 1.5 * before);
  CHECK(clamped.sigma().x() < 1.9 * before);
}

TEST_CASE("healthy spread: with a clamp, a higher vibration level is still learned", "[spread]") {
  // The level triples (a manoeuvre, a worn propeller): within a few time constants the
  // clamped spread gets there too.
  HealthySpread s = learn_noise({0.1, 0.1, 0.1}, 5.0, 18, 5.0);
  std::mt19937 rng(19);
  std::normal_distribution<double> n(0.0, 0.3);
  for (double t = 0.0; t < 30.0; t += kDt) s.learn(Vec3(n(rng), n(rng), n(rng)), kDt, 5.0, 5.0);
  CHECK(s.sigma().x() == Approx(0.3).epsilon(0.15));
}
