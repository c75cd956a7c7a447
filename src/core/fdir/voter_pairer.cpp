// FramePairer: time alignment of the IMUs' frames (CONVENTIONS.md: rows are
// paired by t within half a sample period; a row one IMU lacks is a missed
// sample of that IMU). Each IMU's period is its own (stream_period.hpp), so IMUs at
// different rates pair too. Fixed rings, no allocation after construction.
#include <algorithm>
#include <bit>
#include <cmath>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

FramePairer::FramePairer(int imu_count, const PairingConfig& config, double sample_period_s)
    : imu_count_(std::clamp(imu_count, 1, kMaxImus)), config_(config) {
  nominal_ns_.fill(seconds_to_ns(sample_period_s));
  for (int i = 0; i < kMaxImus; ++i) clock_[static_cast<std::size_t>(i)].reset(nominal_ns_[0]);
}

FramePairer::FramePairer(int imu_count, const PairingConfig& config,
                         std::span<const double> periods_s)
    : FramePairer(imu_count, config, periods_s.empty() ? 1.0 : periods_s.front()) {
  for (std::size_t i = 0; i < periods_s.size() && i < nominal_ns_.size(); ++i) {
    nominal_ns_[i] = seconds_to_ns(periods_s[i]);
    clock_[i].reset(nominal_ns_[i]);
  }
}

void FramePairer::set_config(const PairingConfig& config) {
  config_ = config;
}

std::uint64_t FramePairer::dropped() const {
  return dropped_;
}

std::int64_t FramePairer::period_ns(int imu) const {
  const detail::StreamPeriod& c = clock_[static_cast<std::size_t>(imu)];
  return c.known() ? c.period_ns() : nominal_ns_[static_cast<std::size_t>(imu)];
}

// Half the shorter period (as configured): within it a frame has one nearest frame of
// the other stream, and no IMU brings two frames to one set.
std::int64_t FramePairer::tolerance_ns(int i, int j) const {
  const double p = static_cast<double>(std::min(period_ns(i), period_ns(j)));
  return std::llround(config_.tolerance_periods * p);
}

// Equal rates: the IMU's previous frame was in the previous set, about a period
// before t0, so it is always due (the wait of before). A slower IMU is due only
// near its next frame, allowing for a frame kEarlyShare of its period early.
bool FramePairer::due(int i, int anchor, std::int64_t t0) const {
  const std::int64_t expected = expected_ns_[static_cast<std::size_t>(i)];
  if (expected == INT64_MIN) return true;  // not paired yet: wait, as for a late one
  const std::int64_t early = std::llround(kEarlyShare * static_cast<double>(period_ns(i)));
  return expected - early <= t0 + tolerance_ns(i, anchor);
}

// The expected stamps that passed by the end of this set's window, and, where a frame
// of the IMU is waiting (in this set or a later one), by half its period before it. At one rate for
// all, an IMU absent from a set misses exactly one sample, as the CSV contract counts a row one IMU
// lacks.
std::uint8_t FramePairer::count_missed(int i, int anchor, std::int64_t t0, std::int64_t head) {
  std::int64_t& e = expected_ns_[static_cast<std::size_t>(i)];
  if (e == INT64_MIN) {
    // Before its first set: an IMU never heard of misses every set (a link dead from
    // power-on is a fault); one heard of has its first frame waiting, and misses none.
    return newest_ns_[static_cast<std::size_t>(i)] == INT64_MIN ? 1 : 0;
  }
  const std::int64_t p = std::max<std::int64_t>(period_ns(i), 1);
  // Never past this set's window: a later set counts its own.
  std::int64_t until = t0 + tolerance_ns(i, anchor) + 1;
  if (head != INT64_MIN) until = std::min(until, head - p / 2);
  if (e >= until) return 0;
  const std::int64_t n = (until - e + p - 1) / p;  // e, e + p, ... below `until`
  e += n * p;
  return static_cast<std::uint8_t>(std::min<std::int64_t>(n, 255));
}

bool FramePairer::push(const ImuFrame& frame) {
  if (frame.imu >= imu_count_) {
    ++dropped_;
    return false;
  }
  Ring& r = rings_[frame.imu];
  const std::int64_t t = frame.sample.t_ns;
  std::int64_t& newest = newest_ns_[frame.imu];
  // A frame that belongs to a set already emitted without it cannot join it any
  // more. An IMU that was in that set has moved on: its next frame starts the next
  // set even when it came early (arrival jitter: a writer late by 1.1 ms at 400 Hz
  // brought two frames 1.06 ms apart, and the second was refused). A frame not
  // newer than this IMU's newest breaks the per-IMU order the pairing relies on.
  const bool member = (last_members_ >> frame.imu) & 1u;
  const bool too_old = !member && last_emitted_ns_ != INT64_MIN &&
                       t <= last_emitted_ns_ + tolerance_ns(frame.imu, last_anchor_);
  const bool out_of_order = newest != INT64_MIN && t <= newest;
  if (!out_of_order) clock_[frame.imu].add(t);  // the stream's rate, paired or not
  if (too_old || out_of_order || r.size == kCapacity) {
    ++dropped_;
    return false;
  }
  newest = t;
  r.buf[static_cast<std::size_t>((r.head + r.size) % kCapacity)] = frame;
  ++r.size;
  return true;
}

bool FramePairer::pop(std::int64_t now_ns, AlignedFrames& out) {
  // The set is anchored at the earliest waiting frame.
  std::int64_t t0 = INT64_MAX;
  int anchor = 0;
  for (int i = 0; i < imu_count_; ++i) {
    const Ring& r = rings_[static_cast<std::size_t>(i)];
    if (r.size == 0) continue;
    const std::int64_t t = r.buf[static_cast<std::size_t>(r.head)].sample.t_ns;
    if (t < t0) t0 = t, anchor = i;
  }
  if (t0 == INT64_MAX) return false;
  // Complete when every IMU has either a frame within the tolerance or a later one
  // (then it skipped this period) or is not due in this window; otherwise wait until
  // `now` is past by max_wait (in the periods of the IMUs waited for).
  std::int64_t wait_ns = -1;
  for (int i = 0; i < imu_count_; ++i) {
    if (rings_[static_cast<std::size_t>(i)].size != 0 || !due(i, anchor, t0)) continue;
    const double wait = config_.max_wait_periods * static_cast<double>(period_ns(i));
    wait_ns = std::max<std::int64_t>(wait_ns, std::llround(wait));
  }
  if (wait_ns >= 0 && now_ns - t0 < wait_ns) return false;
  out = AlignedFrames{};
  std::int64_t sum = 0;
  int n = 0;
  last_members_ = 0;
  for (int i = 0; i < imu_count_; ++i) {
    Ring& r = rings_[static_cast<std::size_t>(i)];
    const auto k = static_cast<std::size_t>(i);
    if (r.size == 0) {
      out.missed[k] = count_missed(i, anchor, t0, INT64_MIN);
      continue;
    }
    const ImuFrame& head = r.buf[static_cast<std::size_t>(r.head)];
    out.missed[k] = count_missed(i, anchor, t0, head.sample.t_ns);
    if (head.sample.t_ns - t0 > tolerance_ns(i, anchor)) continue;  // belongs to a later set
    expected_ns_[k] = head.sample.t_ns + period_ns(i);
    current_[static_cast<std::size_t>(i)] = head;
    out.frame[static_cast<std::size_t>(i)] = &current_[static_cast<std::size_t>(i)];
    r.head = (r.head + 1) % kCapacity;
    --r.size;
    last_members_ |= 1u << i;
    sum += head.sample.t_ns - t0;
    ++n;
  }
  // The set's time: the mean of its frames' times (the IMUs' clocks jitter).
  out.t_ns = t0 + sum / std::max(n, 1);
  if (t0 >= last_emitted_ns_) last_anchor_ = anchor;
  last_emitted_ns_ = std::max(last_emitted_ns_, t0);
  return true;
}

}  // namespace ftimu
