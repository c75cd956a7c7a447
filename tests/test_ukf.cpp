#include <catch2/catch.hpp>

#include "ftimu/core/estimation/ukf.hpp"

using namespace ftimu;

namespace {

// R² as a (flat) manifold: the UKF must then reproduce the linear Kalman filter.
struct Plane {
  using State = Eigen::Vector2d;
  static constexpr int kDim = 2;
  static State plus(const State& x, const VecM<2>& d) { return x + d; }
  static VecM<2> minus(const State& a, const State& b) { return a - b; }
};

}  // namespace

TEST_CASE("unscented weights sum to one for any alpha beta kappa", "[ukf]") {
  for (double alpha : {1e-3, 0.1, 0.5, 1.0})
    for (double kappa : {0.0, 1.0, 3.0}) {
      UnscentedKalmanFilter<Plane> ukf(UnscentedConfig{alpha, 2.0, kappa});
      double sum = 0.0;
      for (int i = 0; i < 5; ++i) sum += ukf.mean_weight(i);
      CHECK(sum == Approx(1.0).margin(1e-9));
    }
}

TEST_CASE("on a linear model the UKF equals the Kalman filter", "[ukf]") {
  // Constant velocity, position measured.
  const double dt = 0.1;
  Eigen::Matrix2d F;
  F << 1, dt, 0, 1;
  const Eigen::Matrix2d Q = Eigen::Vector2d(1e-4, 1e-3).asDiagonal();
  const MatRC<1, 1> R = MatRC<1, 1>::Constant(0.04);
  UnscentedKalmanFilter<Plane> ukf(UnscentedConfig{0.5, 2.0, 1.0});
  UkfState<Plane> mem;
  Eigen::Vector2d x(0, 1);
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  mem.reset(x, P);
  for (int k = 0; k < 50; ++k) {
    ukf.predict(
        mem, [&](const Eigen::Vector2d& s) { return Eigen::Vector2d(F * s); }, Q);
    x = F * x;
    P = F * P * F.transpose() + Q;
    const VecM<1> y = VecM<1>::Constant(0.1 * k * k * dt);
    const auto inn = ukf.innovation<1>(
        mem, [](const Eigen::Vector2d& s) { return VecM<1>(s(0)); }, y, R);
    const double S = P(0, 0) + R(0, 0);
    CHECK(inn.S(0, 0) == Approx(S).epsilon(1e-9));
    CHECK(inn.nis == Approx((y(0) - x(0)) * (y(0) - x(0)) / S).epsilon(1e-9));
    const Eigen::Vector2d K = P.col(0) / S;
    x += K * (y(0) - x(0));
    P -= K * S * K.transpose();
    REQUIRE(ukf.update(mem, inn));
    CHECK((mem.estimate() - x).norm() < 1e-9);
    CHECK((mem.covariance() - P).norm() < 1e-9);
  }
}

TEST_CASE("innovation does not change the state until update is called", "[ukf]") {
  UnscentedKalmanFilter<Plane> ukf;
  UkfState<Plane> mem;
  mem.reset(Eigen::Vector2d(1, 2), Eigen::Matrix2d::Identity());
  const auto inn = ukf.innovation<1>(
      mem, [](const Eigen::Vector2d& s) { return VecM<1>(s(0)); }, VecM<1>::Constant(3.0),
      MatRC<1, 1>::Constant(1.0));
  CHECK(mem.estimate() == Eigen::Vector2d(1, 2));
  CHECK(inn.residual(0) == Approx(2.0));
  CHECK(inn.nis == Approx(2.0));  // 2² / (1 + 1)
  ukf.update(mem, inn);
  CHECK(mem.estimate()(0) == Approx(2.0));
}

TEST_CASE("a covariance that cannot be factorised is repaired, never NaN", "[ukf]") {
  UnscentedKalmanFilter<Plane> ukf;
  UkfState<Plane> mem;
  Eigen::Matrix2d bad;
  bad << 1, 2, 2, 1;  // indefinite
  mem.reset(Eigen::Vector2d(0, 0), bad);
  ukf.predict(
      mem, [](const Eigen::Vector2d& s) { return s; }, Eigen::Matrix2d::Identity() * 1e-6);
  CHECK(mem.estimate().allFinite());
  CHECK(mem.covariance().allFinite());
  CHECK(mem.health.covariance_resets + mem.health.cholesky_repairs >= 1);

  Eigen::Matrix2d nan_cov = Eigen::Matrix2d::Identity();
  nan_cov(0, 1) = nan_cov(1, 0) = std::nan("");
  UnscentedKalmanFilter<Plane> ukf2;
  UkfState<Plane> mem2;
  mem2.reset(Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity());
  // Poison P through the process noise, as a corrupted input would.
  ukf2.predict(
      mem2, [](const Eigen::Vector2d& s) { return s; }, nan_cov);
  ukf2.predict(
      mem2, [](const Eigen::Vector2d& s) { return s; }, Eigen::Matrix2d::Identity() * 1e-6);
  CHECK(mem2.estimate().allFinite());
  CHECK(mem2.covariance().allFinite());
  CHECK(mem2.health.covariance_resets == 1);
}

TEST_CASE("an invalid innovation is refused and counted", "[ukf]") {
  UnscentedKalmanFilter<Plane> ukf;
  UkfState<Plane> mem;
  mem.reset(Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity());
  const auto inn = ukf.innovation<1>(
      mem, [](const Eigen::Vector2d& s) { return VecM<1>(s(0)); }, VecM<1>::Constant(std::nan("")),
      MatRC<1, 1>::Constant(1.0));
  CHECK_FALSE(inn.valid);
  CHECK_FALSE(ukf.update(mem, inn));
  CHECK(mem.health.rejected_updates == 1);
  CHECK(mem.estimate() == Eigen::Vector2d(0, 0));
}
