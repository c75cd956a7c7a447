// The lock-free rings between the daemon's threads. Compile-time capacity: the
// storage is part of the ring object, allocated once at start-up, and push/pop
// are wait-free (one producer, one consumer each).
#pragma once

#include <boost/lockfree/spsc_queue.hpp>

#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"

namespace ftimu::io {

// Reader thread of one IMU → voter thread. 256 frames is 1.28 s at 200 Hz and
// 0.26 s at 1 kHz: far more than the voter can lag without being broken anyway.
inline constexpr std::size_t kFrameRingCapacity = 256;
using FrameRing =
    boost::lockfree::spsc_queue<ImuFrame, boost::lockfree::capacity<kFrameRingCapacity>>;

// Main thread → one RT thread: the live part of a reloaded configuration, by
// value (plain structs, no heap), tagged with the reload's generation that the
// thread acknowledges once applied. Reloads wait for that acknowledgement, so a
// full ring means the thread is not taking them (stalled).
inline constexpr std::size_t kTuningRingCapacity = 4;
struct ReaderTuning {
  FilterConfig filter;
  std::uint64_t generation = 0;
};
struct VoterTuning {
  FdirConfig fdir;
  PairingConfig pairing;
  std::uint64_t generation = 0;
};
template <class T>
using TuningRing = boost::lockfree::spsc_queue<T, boost::lockfree::capacity<kTuningRingCapacity>>;

// The consumer's end: everything pending is taken, only the newest matters.
template <class T>
bool take_newest(TuningRing<T>& ring, T& out) {
  bool got = false;
  while (ring.pop(out)) got = true;
  return got;
}

}  // namespace ftimu::io
