#include "ftimu/core/fdir/alarm_rate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ftimu::detail {

namespace {
constexpr double kSecondsPerHour = 3600.0;
}

// Probability-weighted moments of the sorted sample: b0 the mean, b1 the mean of
// x_(i) (i − 1)/(n − 1); then β = (2 b1 − b0)/ln 2 and μ = b0 − γ β (γ Euler's).
GumbelFit fit_block_maxima(std::span<const double> maxima, double block_s) {
  GumbelFit fit;
  fit.block_s = block_s;
  fit.blocks = static_cast<int>(maxima.size());
  if (fit.blocks < 2) return fit;
  std::vector<double> x(maxima.begin(), maxima.end());
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double b0 = 0.0, b1 = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    b0 += x[i];
    b1 += x[i] * static_cast<double>(i) / (n - 1.0);
  }
  b0 /= n;
  b1 /= n;
  // Identical maxima (a statistic that never moves) leave no spread: a scale of a
  // millionth of the level keeps the law defined and says "never beyond it".
  const double floor = 1e-6 * std::max(std::abs(b0), 1e-9);
  fit.scale = std::max((2.0 * b1 - b0) / std::numbers::ln2, floor);
  fit.location = b0 - std::numbers::egamma * fit.scale;
  return fit;
}

double exceedance_per_hour(const GumbelFit& fit, double level) {
  if (!fit.valid()) return 0.0;
  const double p = -std::expm1(-std::exp(-(level - fit.location) / fit.scale));
  return p * kSecondsPerHour / fit.block_s;
}

double level_for_rate(const GumbelFit& fit, double per_hour) {
  const double p = std::clamp(per_hour * fit.block_s / kSecondsPerHour, 1e-300, 1.0 - 1e-12);
  return fit.location - fit.scale * std::log(-std::log1p(-p));
}

BlockMaxima::BlockMaxima(double window_s, double block_s)
    : window_ns_(static_cast<std::int64_t>(std::llround(window_s * 1e9))),
      block_s_(block_s),
      block_ns_(std::max<std::int64_t>(1, std::llround(block_s * 1e9))) {}

void BlockMaxima::push(std::int64_t t_ns, double value) {
  while (!window_.empty() && window_.back().value >= value) window_.pop_back();
  window_.push_back({t_ns, value});
  while (window_.front().t_ns < t_ns - window_ns_) window_.pop_front();
  const double sustained = window_.front().value;
  largest_ = std::max(largest_, sustained);
  if (block_start_ns_ == INT64_MIN) {
    block_start_ns_ = t_ns;
    block_max_ = sustained;
    return;
  }
  if (t_ns - block_start_ns_ >= block_ns_) {
    maxima_.push_back(block_max_);
    // A gap longer than a block (the statistic undefined meanwhile) starts afresh.
    block_start_ns_ += block_ns_ * ((t_ns - block_start_ns_) / block_ns_);
    block_max_ = sustained;
    return;
  }
  block_max_ = std::max(block_max_, sustained);
}

}  // namespace ftimu::detail
