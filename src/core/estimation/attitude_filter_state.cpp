#include "ftimu/core/estimation/attitude_filter_state.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu {
namespace {

// The filter renormalises q every step and q_g every step (rounding keeps |q| within a few
// 1e-16 of one); a stored quaternion further off than this was not written by the filter.
constexpr double kUnitTolerance = 1e-9;

// P is exactly symmetric after every predict and update; the covariance set at an
// initialisation, Rᵀ·P_earth·R, only to rounding.
constexpr double kSymmetryTolerance = 1e-12;

bool unit_quaternion(const PlainQuat& q) {
  return q.all_finite() && std::abs(q.view().norm() - 1.0) <= kUnitTolerance;
}

template <int N>
bool covariance(const PlainMatrix<N, N>& P) {
  if (!P.all_finite()) return false;
  const auto A = P.view();
  for (int j = 0; j < N; ++j)
    for (int i = j + 1; i < N; ++i)
      if (std::abs(A(i, j) - A(j, i)) >
          kSymmetryTolerance * std::max(std::sqrt(std::abs(A(i, i) * A(j, j))), 1e-300))
        return false;
  MatRC<N, N> L;
  return cholesky<N>(A, L);
}

bool published(const AttitudeFilterState::Published& p) {
  return p.accel_predicted.all_finite() && p.mag_predicted.all_finite() &&
         std::isfinite(p.accel_nis) && std::isfinite(p.heading_residual) &&
         std::isfinite(p.heading_nis) && std::isfinite(p.accel_noise_scale) &&
         std::isfinite(p.mag_noise_scale) && p.mag_use <= MagUse::kLearned;
}

bool tilt_valid(const TiltCheckState& t) {
  return plain_bool(t.aligned) && plain_bool(t.window_open) && t.passes >= 0 &&
         t.passes <= kTiltPasses && unit_quaternion(t.q) && all_finite(t.velocity) &&
         all_finite(t.tau_sums) && all_finite(t.v_sums[0]) && all_finite(t.v_sums[1]);
}

}  // namespace

bool is_valid(const AttitudeFilterState& s) {
  if (!plain_bool(s.initialized) || !plain_bool(s.mag_learned) || !plain_bool(s.at_rest))
    return false;
  if (!unit_quaternion(s.ukf.x.q) || !s.ukf.x.b.all_finite()) return false;
  if (!covariance(s.ukf.P) || !covariance(s.ukf.reset_cov)) return false;
  if (!s.last_gyro.all_finite() || !unit_quaternion(s.strapdown) || !is_valid(s.prefilter))
    return false;
  // A learned reference is compared against by its norm and dip: it must have both.
  if (!s.mag_reference.all_finite() || (s.mag_learned && !(s.mag_reference.view().norm() > 0.0)))
    return false;
  if (!(s.mag_disturbed_s >= 0.0) || !std::isfinite(s.mag_disturbed_s)) return false;
  if (!(s.spike.mean_change >= 0.0) || !std::isfinite(s.spike.mean_change) ||
      !(s.spike.learned_s >= 0.0) || !std::isfinite(s.spike.learned_s))
    return false;
  if (!tilt_valid(s.tilt)) return false;
  return s.rest.valid() && published(s.published);
}

}  // namespace ftimu
