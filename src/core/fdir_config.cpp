// Range checks of PairingConfig and FdirConfig. Every check is written as
// "!(value inside range)" so that NaN, which compares false with everything, is
// always rejected.
#include "ftimu/core/fdir_config.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ftimu/core/range_check.hpp"

namespace ftimu {
namespace {

using Checker = RangeChecker;

void check_sensor(Checker& c, const std::string& s, const SensorFdirConfig& z) {
  c.positive(s + ".alert_threshold", z.alert_threshold);
  // Windows may be 0 ("on the first sample"); negative or infinite ones are typos.
  c.non_negative(s + ".alert_window", z.alert_window);
  c.positive(s + ".clear_threshold", z.clear_threshold);
  c.non_negative(s + ".clear_window", z.clear_window);
  c.positive(s + ".fault_threshold", z.fault_threshold);
  c.non_negative(s + ".fault_window", z.fault_window);
  c.positive(s + ".recover_threshold", z.recover_threshold);
  c.non_negative(s + ".probation", z.probation);
  c.non_negative(s + ".stuck_window", z.stuck_window);
  // A tolerance of a quarter of the reading would blind detection; MEMS parts of
  // one type differ by a few %.
  c.closed(s + ".relative_threshold", z.relative_threshold, 0.0, 0.25, "[0, 0.25]");
  c.not_above(s + ".clear_threshold", z.clear_threshold, s + ".alert_threshold", z.alert_threshold);
  c.not_above(s + ".recover_threshold", z.recover_threshold, s + ".fault_threshold",
              z.fault_threshold);
}

}  // namespace

std::vector<ConfigIssue> validate(const PairingConfig& p, const std::string& prefix) {
  std::vector<ConfigIssue> issues;
  Checker c(issues, prefix);
  // Past half a period, two consecutive frames of one IMU would be one set's.
  if (!(p.tolerance_periods > 0.0 && p.tolerance_periods <= 0.5))
    c.fail("tolerance_periods", "must be in (0, 0.5] sample periods", p.tolerance_periods);
  // The pairer holds 32 frames per IMU: a longer wait would overflow it.
  if (!(p.max_wait_periods >= 0.0 && p.max_wait_periods <= 16.0))
    c.fail("max_wait_periods", "must be in [0, 16] sample periods", p.max_wait_periods);
  return issues;
}

std::vector<ConfigIssue> validate(const FdirConfig& f, const std::string& prefix) {
  std::vector<ConfigIssue> issues;
  Checker c(issues, prefix);
  check_sensor(c, "accel", f.accel);
  check_sensor(c, "gyro", f.gyro);
  check_sensor(c, "mag", f.mag);
  c.positive("mag.norm_fault_threshold", f.mag.norm_fault_threshold);
  c.non_negative("mag.norm_fault_window", f.mag.norm_fault_window);
  c.positive("mag.norm_recover_threshold", f.mag.norm_recover_threshold);
  c.not_above("mag.norm_recover_threshold", f.mag.norm_recover_threshold,
              "mag.norm_fault_threshold", f.mag.norm_fault_threshold);
  c.non_negative("startup_time", f.startup_time);
  c.positive("undecidable_after", f.undecidable_after);
  c.positive("undecidable_retry", f.undecidable_retry);
  c.positive("residual_time_constant", f.residual_time_constant);
  c.positive("offset_time_constant", f.offset_time_constant);
  c.positive("bias_time_constant", f.bias_time_constant);

  c.closed("spread.factor", f.spread.factor, 0.0, 50.0, "[0, 50]");
  c.positive("spread.time_constant", f.spread.time_constant);
  c.positive("spread.slow_time_constant", f.spread.slow_time_constant);

  c.positive("link.timeout", f.link.timeout);
  if (!(f.link.missed_fraction > 0.0 && f.link.missed_fraction <= 1.0))
    c.fail("link.missed_fraction", "must be in (0, 1]", f.link.missed_fraction);
  c.positive("link.window", f.link.window);
  c.non_negative("link.probation", f.link.probation);

  c.positive("triplex.accel_threshold", f.triplex.accel_threshold);
  c.positive("triplex.gyro_threshold", f.triplex.gyro_threshold);
  c.positive("triplex.mag_threshold", f.triplex.mag_threshold);
  c.non_negative("triplex.persistence", f.triplex.persistence);

  c.positive("output.blend_time_constant", f.output.blend_time_constant);
  c.positive("output.alignment_time_constant", f.output.alignment_time_constant);
  // Angles beyond π are not rotations any more.
  c.closed("output.readmit_attitude", f.output.readmit_attitude, 1e-6, 3.14159265358979, "(0, pi]");
  c.closed("output.max_step", f.output.max_step, 1e-6, 3.14159265358979, "(0, pi]");
  return issues;
}

}  // namespace ftimu
