// Host time stamps for the IMU samples of one serial read.
//
// The reader stamps a sample when its bytes arrive. Several frames in one read
// (the reader woke late, or the USB adapter delivered them together) would share
// that time: the pairer then takes the first as this period's and refuses the
// others as too old, and the filter integrates the whole interval in one step.
// The boards number their samples in their own clock (HIGHRES_IMU time_usec,
// the native frame's device time), so the read's time stamps the newest sample
// and each earlier one goes back by its device-time distance to the newest.
// Pure: no clock, no I/O; the reader passes the read's time.
#pragma once

#include <cstdint>
#include <span>

#include "ftimu/core/imu_sample.hpp"

namespace ftimu {

struct ReadSample {
  ImuSample sample;                  // t_ns: set by stamp_read
  std::uint64_t device_time_us = 0;  // the board's own time of the sample
};

struct ReadStamps {
  std::int64_t last_ns = 0;        // the newest stamp given (pass it to the next call)
  std::uint32_t clamped = 0;       // stamps moved forward to keep time increasing
  bool device_times_used = false;  // false: the chunk's device times were not usable
};

// `last_ns`: the previous read's newest stamp; every stamp comes out after it, 1 µs
// apart at least. Device times are used only when they increase through the chunk
// and the chunk spans less than `max_span_ns` (a board clock that jumped or
// restarted mid-chunk would otherwise throw stamps far back); else every sample
// takes the read's time and the 1 µs spreading, as before this function existed.
ReadStamps stamp_read(std::span<ReadSample> chunk, std::int64_t read_ns, std::int64_t last_ns,
                      std::int64_t max_span_ns = 1'000'000'000);

}  // namespace ftimu
