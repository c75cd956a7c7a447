// Host time stamps for the IMU samples of one serial read.
//
// The reader stamps a sample when its bytes arrive. Several frames in one read
// (the reader woke late, or the USB adapter delivered them together) would share
// that time: the pairer then takes the first as this period's and refuses the
// others as too old, and the filter integrates the whole interval in one step.
// The boards number their samples in their own clock (HIGHRES_IMU time_usec,
// the native frame's device time), so a sample is stamped by its device time plus
// the board-to-host offset, and the offset is measured on the reads themselves:
// every read gives read time − device time = offset + that read's delay, delays
// are never negative, so the least of them is the truest (the rule NTP and chrony
// filter by). The estimate leaks upward slowly, to follow a board clock that runs
// slower than the host's; a late read then moves no stamp, where stamping by the
// read's time moved every stamp of that read by its delay.
// Pure: no clock, no I/O; the reader passes the read's time.
#pragma once

#include <cstdint>
#include <span>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu {

struct ReadSample {
  ImuSample sample;                  // t_ns: set by stamp_read
  std::uint64_t device_time_us = 0;  // the board's own time of the sample
};

// One link's board clock against the host's. A fresh one (or one after a link
// reopened) knows nothing: its first read sets the offset.
struct ReadClock {
  std::int64_t last_ns = 0;       // the newest stamp given; stamps only increase
  bool locked = false;            // offset measured
  std::uint64_t offset_ns = 0;    // host − device time (unsigned: wraps, read as differences)
  std::int64_t last_read_ns = 0;  // the read that last updated the offset
  std::uint64_t last_device_us = 0;
};

struct ReadStampLimits {
  // Upward leak of the offset, as a fraction of the time between reads: a board clock
  // up to this much slower than the host's is followed (crystals: 1e-4; ceramic
  // resonators: ≤ 5e-3; faster clocks are followed at once, the least delay winning),
  // and no late read moves the stamps by more than this share of its interval.
  double leak = 0.01;
  // A chunk spanning more than this, device time that goes back, or a read whose
  // delay exceeds the estimate by more than this (a board clock that jumped or
  // restarted) is not trusted: the offset is measured afresh.
  std::int64_t max_span_ns = 1'000'000'000;
  std::int64_t max_delay_ns = 100'000'000;
};

struct ReadStamps {
  std::uint32_t clamped = 0;       // stamps moved forward to keep time increasing
  bool device_times_used = false;  // false: the chunk's device times were not usable
  bool relocked = false;           // the offset was measured afresh on this read
  // ... because the board's time went back, or ahead by more than max_span_ns, between
  // reads less than max_span_ns apart (a board clock that restarted or jumped; not a
  // link that was silent, nor a late read).
  bool clock_jumped = false;
};

// Stamps every sample of `chunk` (oldest first), read at host time `read_ns`. Every
// stamp is after clock.last_ns (1 µs apart at least) and none after read_ns. Without
// usable device times every sample takes the read's time and the 1 µs spreading.
ReadStamps stamp_read(std::span<ReadSample> chunk, std::int64_t read_ns, ReadClock& clock,
                      const ReadStampLimits& limits = {});

}  // namespace ftimu
