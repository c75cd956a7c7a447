#include "ftimu/core/fdir/stream_period.hpp"

#include <algorithm>

namespace ftimu::detail {

void StreamPeriod::reset(std::int64_t nominal_ns) {
  period_ns_ = std::max<std::int64_t>(nominal_ns, 0);
  intervals_.fill(period_ns_);
  next_ = 0;
  last_ns_ = INT64_MIN;
}

void StreamPeriod::add(std::int64_t t_ns) {
  const std::int64_t last = last_ns_;
  last_ns_ = std::max(last_ns_, t_ns);
  if (last == INT64_MIN || t_ns <= last) return;
  const std::int64_t dt = t_ns - last;
  if (period_ns_ == 0) intervals_.fill(dt);  // the first interval stands for all until others come
  intervals_[static_cast<std::size_t>(next_)] = dt;
  next_ = (next_ + 1) % kIntervals;
  // A partial sort of 15 numbers, on a copy so the ring keeps its order of arrival.
  std::array<std::int64_t, kIntervals> sorted = intervals_;
  std::nth_element(sorted.begin(), sorted.begin() + kQuantile, sorted.end());
  period_ns_ = sorted[kQuantile];
}

}  // namespace ftimu::detail
