// The lock-free rings between the daemon's threads. Compile-time capacity: the
// storage is part of the ring object, allocated once at start-up, and push/pop
// are wait-free (one producer, one consumer each).
#pragma once

#include <boost/lockfree/spsc_queue.hpp>

#include "ftimu/core/fdir_types.hpp"

namespace ftimu::io {

// Reader thread of one IMU → voter thread. 256 frames is 1.28 s at 200 Hz and
// 0.26 s at 1 kHz: far more than the voter can lag without being broken anyway.
inline constexpr std::size_t kFrameRingCapacity = 256;
using FrameRing =
    boost::lockfree::spsc_queue<ImuFrame, boost::lockfree::capacity<kFrameRingCapacity>>;

}  // namespace ftimu::io
