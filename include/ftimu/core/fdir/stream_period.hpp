// The sample period of one IMU's stream, learned from the stamps of its own frames
// (issue 18, item 4): IMUs at different rates are paired, and their links judged,
// each against its own rate, not against one nominal rate for all. Fixed-size,
// allocation-free: it runs on the daemon's voter thread.
#pragma once

#include <array>
#include <cstdint>

namespace ftimu::detail {

// The lower quartile of the last kIntervals intervals between consecutive stamps. Not
// the mean: a missed sample doubles an interval, and a link losing 30 % of its samples
// (the golden dropout flight) has more than half of 15 intervals doubled now and then,
// which moved the median to twice the period. The quartile stands while fewer than
// three quarters of the intervals are long; stamps jitter by a small share of a period
// (they are the device's sample times mapped to the host's clock), which biases it
// low by about one interval σ. It starts from a nominal period (a configured rate, or
// the first interval seen) and follows a stream whose real rate differs within a few
// frames.
class StreamPeriod {
 public:
  static constexpr int kIntervals = 15;
  static constexpr int kQuantile = kIntervals / 4;  // the 4th shortest

  // `nominal_ns` <= 0: unknown until the first interval.
  StreamPeriod() { reset(0); }
  explicit StreamPeriod(std::int64_t nominal_ns) { reset(nominal_ns); }
  void reset(std::int64_t nominal_ns);
  // One frame's stamp. An interval <= 0 (a repeated or reordered stamp) is not learned.
  void add(std::int64_t t_ns);

  bool known() const { return period_ns_ > 0; }
  std::int64_t period_ns() const { return period_ns_; }  // 0 while unknown
  std::int64_t last_ns() const { return last_ns_; }      // INT64_MIN before the first stamp

 private:
  std::array<std::int64_t, kIntervals> intervals_{};
  int next_ = 0;
  std::int64_t period_ns_ = 0;
  std::int64_t last_ns_ = INT64_MIN;
};

}  // namespace ftimu::detail
