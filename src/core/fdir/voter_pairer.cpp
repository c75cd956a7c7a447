// FramePairer: time alignment of the IMUs' frames (CONVENTIONS.md: rows are
// paired by t within half a sample period; a row one IMU lacks is a missed
// sample of that IMU). Fixed rings, no allocation after construction.
#include <algorithm>
#include <bit>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

FramePairer::FramePairer(int imu_count, const PairingConfig& config, double sample_period_s)
    : imu_count_(std::clamp(imu_count, 1, kMaxImus)), period_s_(sample_period_s) {
  set_config(config);
}

void FramePairer::set_config(const PairingConfig& config) {
  config_ = config;
  tol_ns_ = seconds_to_ns(config.tolerance_periods * period_s_);
  wait_ns_ = seconds_to_ns(config.max_wait_periods * period_s_);
}

std::uint64_t FramePairer::dropped() const {
  return dropped_;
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
  const bool too_old = !member && last_emitted_ns_ != INT64_MIN && t <= last_emitted_ns_ + tol_ns_;
  const bool out_of_order = newest != INT64_MIN && t <= newest;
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
  for (int i = 0; i < imu_count_; ++i) {
    const Ring& r = rings_[static_cast<std::size_t>(i)];
    if (r.size > 0) t0 = std::min(t0, r.buf[static_cast<std::size_t>(r.head)].sample.t_ns);
  }
  if (t0 == INT64_MAX) return false;
  // Complete when every IMU has either a frame within the tolerance or a later one
  // (then it skipped this period); otherwise wait until `now` is past by max_wait.
  bool complete = true;
  for (int i = 0; i < imu_count_; ++i) {
    const Ring& r = rings_[static_cast<std::size_t>(i)];
    if (r.size == 0) complete = false;
  }
  if (!complete && now_ns - t0 < wait_ns_) return false;
  out = AlignedFrames{};
  std::int64_t sum = 0;
  int n = 0;
  last_members_ = 0;
  for (int i = 0; i < imu_count_; ++i) {
    Ring& r = rings_[static_cast<std::size_t>(i)];
    if (r.size == 0) continue;
    const ImuFrame& head = r.buf[static_cast<std::size_t>(r.head)];
    if (head.sample.t_ns - t0 > tol_ns_) continue;  // belongs to a later set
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
  last_emitted_ns_ = std::max(last_emitted_ns_, t0);
  return true;
}

}  // namespace ftimu
