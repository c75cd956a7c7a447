// The false-alarm rate of a threshold from fault-free data (alarm_rate.hpp): the Gumbel
// fit of block maxima, its rate and inverse, and the sustained level an automaton's
// alert window sees. Seeded RNGs, injected time.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "ftimu/core/fdir/alarm_rate.hpp"

using namespace ftimu::detail;

namespace {

constexpr std::int64_t kStepNs = 10'000'000;  // 100 Hz

std::vector<double> gumbel_sample(double mu, double beta, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(1e-12, 1.0);
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(mu - beta * std::log(-std::log(u(rng))));
  return x;
}

}  // namespace

TEST_CASE("a Gumbel fit of block maxima recovers the law they were drawn from", "[alarm_rate]") {
  const std::vector<double> x = gumbel_sample(3.0, 0.5, 4000, 21);
  const GumbelFit fit = fit_block_maxima(x, 5.0);
  REQUIRE(fit.valid());
  CHECK(fit.location == Approx(3.0).margin(0.03));
  CHECK(fit.scale == Approx(0.5).epsilon(0.05));
  CHECK(fit.blocks == 4000);
}

TEST_CASE("the level for a rate is the inverse of the rate at a level, and falls as the rate rises",
          "[alarm_rate]") {
  GumbelFit fit;
  fit.location = 1.0;
  fit.scale = 0.2;
  fit.block_s = 5.0;
  fit.blocks = 100;
  for (double rate : {1e-4, 1e-2, 1.0, 100.0})
    CHECK(exceedance_per_hour(fit, level_for_rate(fit, rate)) == Approx(rate).epsilon(1e-9));
  CHECK(level_for_rate(fit, 1e-4) > level_for_rate(fit, 1e-2));
  CHECK(level_for_rate(fit, 1e-2) > level_for_rate(fit, 1.0));
  // A rate beyond one alarm per block is capped there, not a NaN.
  CHECK(std::isfinite(level_for_rate(fit, 1e6)));
}

TEST_CASE("too few block maxima give no fit, and identical ones a fit that never goes beyond them",
          "[alarm_rate]") {
  const std::vector<double> one = {0.4};
  CHECK_FALSE(fit_block_maxima(one, 5.0).valid());
  CHECK(exceedance_per_hour(fit_block_maxima(one, 5.0), 0.0) == 0.0);
  const std::vector<double> same(50, 0.4);
  const GumbelFit fit = fit_block_maxima(same, 5.0);
  REQUIRE(fit.valid());
  CHECK(exceedance_per_hour(fit, 0.41) < 1e-100);
}

TEST_CASE("a value above the others for less than the window is not a sustained level",
          "[alarm_rate]") {
  // 0.02 s at 100 Hz: a level is sustained when it holds over three samples.
  BlockMaxima spike(0.02, 5.0), plateau(0.02, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t t = i * kStepNs;
    spike.push(t, i == 300 || i == 301 ? 10.0 : 1.0);
    plateau.push(t, i >= 300 && i <= 302 ? 10.0 : 1.0);
  }
  CHECK(spike.largest() == 1.0);
  CHECK(plateau.largest() == 10.0);
}

TEST_CASE("block maxima are taken over whole blocks of their length", "[alarm_rate]") {
  BlockMaxima b(0.0, 5.0);
  // 20.5 s at 100 Hz, the value the index of its 5 s block plus a bump at 2 s into each.
  for (int i = 0; i < 2050; ++i) {
    const int block = i / 500;
    b.push(i * kStepNs, block + (i % 500 == 200 ? 0.5 : 0.0));
  }
  REQUIRE(b.maxima().size() == 4);  // the last 0.5 s is not a whole block
  for (std::size_t k = 0; k < 4; ++k) CHECK(b.maxima()[k] == Approx(static_cast<double>(k) + 0.5));
  CHECK(b.seconds() == Approx(20.0));
}

namespace {

// Fitted on 2 h of a statistic, the level it should cross once every 2 h; counted on
// the next 40 h: the blocks in which its sustained level goes beyond it.
int crossings_in_40_h(const std::function<double()>& sample, double window) {
  const double block = 5.0;
  BlockMaxima fit_part(window, block), check_part(window, block);
  const std::int64_t fit_steps = 2 * 3600 * 100, check_steps = 40 * 3600 * 100;
  for (std::int64_t i = 0; i < fit_steps + check_steps; ++i)
    (i < fit_steps ? fit_part : check_part).push(i * kStepNs, sample());
  const double level = level_for_rate(fit_block_maxima(fit_part.maxima(), block), 0.5);
  int crossed = 0;
  for (double m : check_part.maxima()) crossed += m > level;
  return crossed;
}

}  // namespace

TEST_CASE("on an exponential tail the rate predicted from 2 h is the rate counted over 40 h more",
          "[alarm_rate]") {
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> e(1.0);
  const int crossed = crossings_in_40_h([&] { return e(rng); }, 0.0);
  // 20 expected; a Poisson count's 95 % range is 12-29, the fit's own error widens it.
  CHECK(crossed >= 8);
  CHECK(crossed <= 40);
}

TEST_CASE("on a Gaussian tail the predicted rate errs on the side of more alarms", "[alarm_rate]") {
  // |AR(1)| Gaussian noise at 100 Hz (a low-passed vibration difference, correlation time
  // 0.1 s): its block maxima reach the Gumbel law slowly, from a lighter tail, so the fit
  // over-predicts the alarms (1 counted in 40 h where it predicts 20, seed 5).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double a = std::exp(-0.01 / 0.1);
  double x = 0.0;
  const int crossed = crossings_in_40_h(
      [&] {
        x = a * x + std::sqrt(1.0 - a * a) * n(rng);
        return std::abs(x);
      },
      0.02);
  CHECK(crossed <= 20);
}
