// Range checks of FilterConfig. Every check is written as "!(value inside range)"
// so that NaN, which compares false with everything, is always rejected.
#include "ftimu/core/filter_config.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ftimu/core/range_check.hpp"

#include "ftimu/core/rotation.hpp"

namespace ftimu {
namespace {

using Checker = RangeChecker;

}  // namespace

std::vector<ConfigIssue> validate(const FilterConfig& c, const std::string& prefix) {
  std::vector<ConfigIssue> issues;
  Checker check(issues, prefix);

  // α = 0 collapses every sigma point onto the mean; α > 1 spreads them beyond the
  // region where the linearisation error is bounded (Julier's scaled transform).
  const UnscentedConfig& u = c.unscented;
  if (!(u.alpha > 0.0 && u.alpha <= 1.0))
    check.fail("unscented.alpha", "must be in (0, 1]", u.alpha);
  check.non_negative("unscented.beta", u.beta);
  // κ ≥ 0 keeps n + κ > 0 for every state size n, so λ + n = α²(n + κ) stays positive.
  check.non_negative("unscented.kappa", u.kappa);

  check.positive("gyro_noise_density", c.gyro_noise_density);
  // Zero would freeze the bias estimate after start-up: its covariance could only shrink.
  check.positive("gyro_bias_random_walk", c.gyro_bias_random_walk);
  check.positive("gyro_bias_time_constant", c.gyro_bias_time_constant);

  check.non_negative("accel_filter_time_constant", c.accel_filter_time_constant);  // 0: raw
  check.positive("accel_noise_density", c.accel_noise_density);
  check.positive("accel_norm_tolerance", c.accel_norm_tolerance);
  check.positive("accel_gate", c.accel_gate);

  check.positive("mag_noise_density", c.mag_noise_density);
  check.positive("mag_norm_tolerance", c.mag_norm_tolerance);
  check.positive("mag_dip_tolerance", c.mag_dip_tolerance);
  check.positive("mag_reject_norm", c.mag_reject_norm);
  // A dip departure cannot exceed π, so a larger threshold would silently mean "never".
  if (!(c.mag_reject_dip > 0.0 && c.mag_reject_dip <= kPi))
    check.fail("mag_reject_dip", "must be in (0, pi]", c.mag_reject_dip);
  check.positive("mag_gate", c.mag_gate);
  check.non_negative("mag_relearn_after", c.mag_relearn_after);
  check.closed("declination", c.declination, -kPi, kPi, "[-pi, pi]");

  // Rejecting at or below the point where σ² merely doubles would skip the
  // de-weighting band entirely: every mildly disturbed sample would be thrown away.
  if (c.mag_reject_norm <= c.mag_norm_tolerance)
    check.fail("mag_reject_norm",
               "must exceed mag_norm_tolerance (" + shortest_number(c.mag_norm_tolerance) + ")",
               c.mag_reject_norm);
  if (c.mag_reject_dip <= c.mag_dip_tolerance)
    check.fail("mag_reject_dip",
               "must exceed mag_dip_tolerance (" + shortest_number(c.mag_dip_tolerance) + ")",
               c.mag_reject_dip);

  // σ beyond π is no longer an angle uncertainty: the sigma points would wrap around.
  if (!(c.initial_tilt_sigma > 0.0 && c.initial_tilt_sigma <= kPi))
    check.fail("initial_tilt_sigma", "must be in (0, pi]", c.initial_tilt_sigma);
  if (!(c.initial_heading_sigma > 0.0 && c.initial_heading_sigma <= kPi))
    check.fail("initial_heading_sigma", "must be in (0, pi]", c.initial_heading_sigma);
  check.positive("initial_bias_sigma", c.initial_bias_sigma);
  check.positive("max_sample_gap", c.max_sample_gap);
  // A window needs two samples at any rate the daemon takes; beyond a minute the update
  // would come too late to matter and a slow drift of the board would blur its mean.
  check.closed("rest_window", c.rest_window, 0.0, 60.0, "[0, 60] s");
  check.positive("rest_gyro_std", c.rest_gyro_std);
  check.positive("rest_accel_std", c.rest_accel_std);
  check.positive("rest_max_rate", c.rest_max_rate);
  // Surface gravity spans 9.78 (equator) to 9.83 (poles); outside [9.7, 9.9] the value
  // is a unit mistake (g instead of m/s²) or a typo, not a location.
  check.closed("gravity", c.gravity, 9.7, 9.9, "[9.7, 9.9] m/s^2");
  return issues;
}

}  // namespace ftimu
