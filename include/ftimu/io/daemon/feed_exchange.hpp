// The daemon's end of the sensor-level reconfiguration (core/fdir/sensor_feed.hpp):
// each reader thread publishes its IMU's newest accepted readings, and the voter thread
// the feeds of every filter; a reader whose filter is fed from another IMU reads that
// IMU's slot before its step. Lock-free both ways: one writer per slot, a sequence
// counter around the words (a seqlock), every word an atomic, so a reader never blocks
// a writer and a torn read is retried or skipped, never used.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "ftimu/core/fdir/sensor_feed.hpp"

namespace ftimu::io {

// One writer, any number of readers; T trivially copyable, a few words.
template <class T>
class SeqSlot {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  void store(const T& v) {
    std::array<std::uint64_t, kWords> w{};
    std::memcpy(w.data(), &v, sizeof(T));
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);  // odd: being written
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  // False when every attempt met a write in progress (the caller keeps what it had).
  bool load(T& out) const {
    for (int attempt = 0; attempt < 4; ++attempt) {
      const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      std::array<std::uint64_t, kWords> w{};
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) != s0) continue;
      std::memcpy(static_cast<void*>(&out), w.data(), sizeof(T));  // trivially copyable
      return true;
    }
    return false;
  }
  // Changes with every store (readers compare it to skip an unchanged slot).
  std::uint32_t version() const { return seq_.load(std::memory_order_acquire); }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

class FeedExchange {
 public:
  // Reader thread of IMU i: its newest accepted sample.
  void publish_source(int i, const ImuSample& s);
  // Voter thread: the feeds of every filter and the age limit of a source
  // (fdir.reconfiguration.max_source_age); only the slots that changed are written.
  void publish_feeds(const std::array<FilterFeeds, kMaxImus>& feeds, double max_source_age_s);

  // Reader thread of IMU i: its feeds, when they changed since `version` (updated).
  bool take_feeds(int i, std::uint32_t& version, FilterFeeds& feeds, double& max_age_s) const;
  // Reader thread: IMU j's newest readings into `out` (kept as they were on a torn read).
  void read_source(int j, SourceSample& out) const;

 private:
  struct PlainSource {
    std::int64_t accel_t_ns, mag_t_ns;
    double accel[3], mag[3];
  };
  struct PlainFeed {
    double rotation[4];  // w, x, y, z
    double gain;
    std::int8_t from;
  };
  struct PlainSeed {
    std::int64_t t_ns;
    double q[4];  // w, x, y, z
    std::uint32_t generation;
  };
  struct PlainFeeds {
    PlainFeed accel, mag;
    PlainSeed seed;
    double max_age_s;
  };
  std::array<SeqSlot<PlainSource>, kMaxImus> sources_{};
  std::array<SeqSlot<PlainFeeds>, kMaxImus> feeds_{};
  // The voter thread's own copy of what it last wrote (written and read by it only).
  std::array<FilterFeeds, kMaxImus> written_{};
  double written_age_s_ = -1.0;
  // A source slot holds the newest readings; its magnetometer part, the newest
  // magnetometer sample: kept by the writer (reader thread i) only.
  std::array<SourceSample, kMaxImus> own_{};
};

}  // namespace ftimu::io
