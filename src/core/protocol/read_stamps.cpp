#include "ftimu/core/protocol/read_stamps.hpp"

#include <algorithm>

namespace ftimu {
namespace {

constexpr std::int64_t kMinStepNs = 1000;  // the filter drops a sample whose time does not advance

// Device times of one chunk are usable when they increase through it and span
// less than the limit.
bool chunk_usable(std::span<const ReadSample> chunk, const ReadStampLimits& limits) {
  for (std::size_t k = 1; k < chunk.size(); ++k)
    if (chunk[k].device_time_us <= chunk[k - 1].device_time_us) return false;
  const std::uint64_t span_us = chunk.back().device_time_us - chunk.front().device_time_us;
  return span_us < static_cast<std::uint64_t>(limits.max_span_ns / 1000);
}

}  // namespace

ReadStamps stamp_read(std::span<ReadSample> chunk, std::int64_t read_ns, ReadClock& clock,
                      const ReadStampLimits& limits) {
  ReadStamps out;
  if (chunk.empty()) return out;
  const std::uint64_t newest_us = chunk.back().device_time_us;
  out.device_times_used = chunk_usable(chunk, limits);
  if (out.device_times_used) {
    // This read's offset sample: the true offset plus the read's delay.
    const std::uint64_t sample = static_cast<std::uint64_t>(read_ns) - newest_us * 1000;
    const std::int64_t since_read = read_ns - clock.last_read_ns;
    const std::uint64_t device_step_us = newest_us - clock.last_device_us;
    const bool fresh = !clock.locked || newest_us <= clock.last_device_us ||
                       device_step_us > static_cast<std::uint64_t>(limits.max_span_ns / 1000) ||
                       since_read > limits.max_span_ns;
    const std::int64_t leaked =
        fresh ? 0 : static_cast<std::int64_t>(limits.leak * static_cast<double>(since_read));
    const std::uint64_t allowed = clock.offset_ns + static_cast<std::uint64_t>(leaked);
    // Signed distance of the sample above the leaked estimate: its extra delay.
    const std::int64_t extra = static_cast<std::int64_t>(sample - allowed);
    if (fresh || extra > limits.max_delay_ns) {
      out.relocked = clock.locked;  // not the first measurement
      // Reads as regular as before, the board's time went back or leapt: its clock.
      out.clock_jumped = clock.locked && since_read <= limits.max_span_ns &&
                         (newest_us <= clock.last_device_us ||
                          device_step_us > static_cast<std::uint64_t>(limits.max_span_ns / 1000));
      clock.offset_ns = sample;
      clock.locked = true;
    } else {
      clock.offset_ns = extra < 0 ? sample : allowed;  // the least delay wins
    }
    clock.last_read_ns = read_ns;
    clock.last_device_us = newest_us;
  }
  for (ReadSample& s : chunk) {
    std::int64_t t = read_ns;
    if (out.device_times_used)  // ≤ read_ns: the offset never exceeds this read's sample
      t = static_cast<std::int64_t>(s.device_time_us * 1000 + clock.offset_ns);
    if (t < clock.last_ns + kMinStepNs) {
      t = clock.last_ns + kMinStepNs;
      ++out.clamped;
    }
    s.sample.t_ns = t;
    clock.last_ns = t;
  }
  return out;
}

}  // namespace ftimu
