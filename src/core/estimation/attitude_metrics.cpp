#include "ftimu/core/estimation/attitude_metrics.hpp"

#include <cmath>
#include <limits>

namespace ftimu {
namespace {

bool usable(const Quat& a, const Quat& b) {
  return a.coeffs().allFinite() && b.coeffs().allFinite();
}

// Mean squared total error angle with the estimate turned by `offset` about earth z.
double mean_square(const std::vector<Quat>& d, double offset) {
  const Quat turn(Eigen::AngleAxisd(offset, Vec3::UnitZ()));
  double sum = 0.0;
  for (const Quat& di : d) {
    const double a = quat_log(turn * di).norm();
    sum += a * a;
  }
  return sum / static_cast<double>(d.size());
}

}  // namespace

double inclination_error(const Quat& estimate, const Quat& reference) {
  const Vec3 up_est = earth_to_body(estimate) * Vec3::UnitZ();
  const Vec3 up_ref = earth_to_body(reference) * Vec3::UnitZ();
  return angle_between(up_est, up_ref);
}

HeadingFreeError heading_free_error(const std::vector<Quat>& estimate,
                                    const std::vector<Quat>& reference,
                                    const std::vector<bool>& use) {
  HeadingFreeError out;
  const std::size_t n = std::min({estimate.size(), reference.size(), use.size()});
  // d_i = q_ref ⊗ q_est⁻¹ turned by the offset is the earth-frame error; its angle is
  // the total error angle (conjugation does not change a rotation's angle).
  std::vector<Quat> d;
  d.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (use[i] && usable(estimate[i], reference[i]))
      d.push_back((estimate[i] * reference[i].conjugate()).normalized());
  out.rows = d.size();
  out.error_rad.assign(n, std::numeric_limits<double>::quiet_NaN());
  if (d.empty()) return out;
  // Coarse scan then golden-section refinement of the heading offset.
  double best = 0.0, best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 180; ++k) {
    const double off = -kPi + 2.0 * kPi * k / 180.0;
    const double c = mean_square(d, off);
    if (c < best_cost) best_cost = c, best = off;
  }
  double lo = best - 2.0 * kPi / 180.0, hi = best + 2.0 * kPi / 180.0;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double f1 = mean_square(d, x1), f2 = mean_square(d, x2);
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - phi * (hi - lo), f1 = mean_square(d, x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + phi * (hi - lo), f2 = mean_square(d, x2);
    }
  }
  out.heading_offset_rad = wrap_pi(0.5 * (lo + hi));
  const Quat turn(Eigen::AngleAxisd(out.heading_offset_rad, Vec3::UnitZ()));
  double sum = 0.0, sum_incl = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i] || !usable(estimate[i], reference[i])) continue;
    const Quat corrected = turn * estimate[i];
    const double a = angle_between(corrected, reference[i]);
    const double inc = inclination_error(estimate[i], reference[i]);
    out.error_rad[i] = a;
    out.max_rad = std::max(out.max_rad, a);
    sum += a * a;
    sum_incl += inc * inc;
  }
  out.rmse_rad = std::sqrt(sum / static_cast<double>(out.rows));
  out.inclination_rmse_rad = std::sqrt(sum_incl / static_cast<double>(out.rows));
  return out;
}

EulerRms euler_rms(const std::vector<Quat>& estimate, const std::vector<Quat>& reference,
                   const std::vector<bool>& use) {
  EulerRms out;
  const std::size_t n = std::min({estimate.size(), reference.size(), use.size()});
  double s = 0.0, c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i] || !usable(estimate[i], reference[i])) continue;
    const double dy = euler_zyx(reference[i]).z() - euler_zyx(estimate[i]).z();
    s += std::sin(dy), c += std::cos(dy);
  }
  out.heading_offset = std::atan2(s, c);
  double sr = 0.0, sp = 0.0, sh = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i] || !usable(estimate[i], reference[i])) continue;
    const Vec3 e = euler_zyx(estimate[i]), r = euler_zyx(reference[i]);
    const double dr = wrap_pi(r.x() - e.x()), dp = r.y() - e.y();
    const double dh = wrap_pi(r.z() - e.z() - out.heading_offset);
    sr += dr * dr, sp += dp * dp, sh += dh * dh;
    ++out.rows;
  }
  if (out.rows == 0) return out;
  const double k = 1.0 / static_cast<double>(out.rows);
  out.roll = std::sqrt(sr * k), out.pitch = std::sqrt(sp * k), out.heading = std::sqrt(sh * k);
  return out;
}

}  // namespace ftimu
