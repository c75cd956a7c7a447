// The daemon's end of the warm restart (core/protocol/warm_state.hpp): each reader thread
// publishes its filter's state, and the voter thread its learned alignments, into
// seqlocked slots (feed_exchange.hpp's SeqSlot: one writer each, no lock, no allocation)
// a few times a second; the housekeeping thread gathers them and writes the file, so no
// real-time thread ever touches a file. At start-up the daemon reads the file once
// (read_warm_state_file) and hands each thread what it restores.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "ftimu/core/protocol/warm_state.hpp"
#include "ftimu/io/daemon/feed_exchange.hpp"

namespace ftimu::io {

struct AlignmentSnapshot {
  bool valid = false;
  PlainQuat align;
};

struct LearningSnapshot {
  bool valid = false;
  std::array<std::uint8_t, FaultTolerantVoter::kLearningBytes> bytes{};
};

class WarmStateSlots {
 public:
  void publish_learning(const LearningSnapshot& l) { learning_.store(l); }
  bool learning(LearningSnapshot& out) const;
  void publish_filter(int imu, const AttitudeFilterState& s) { filters_[at(imu)].store(s); }
  void publish_alignment(int imu, const AlignmentSnapshot& a) { aligns_[at(imu)].store(a); }
  // What the threads last published (housekeeping thread); false where a slot is empty
  // or was being written at every attempt (the caller keeps its last copy).
  bool filter(int imu, AttitudeFilterState& out) const;
  bool alignment(int imu, AlignmentSnapshot& out) const;

 private:
  static std::size_t at(int imu) { return static_cast<std::size_t>(imu); }
  std::array<SeqSlot<AttitudeFilterState>, kMaxImus> filters_{};
  std::array<SeqSlot<AlignmentSnapshot>, kMaxImus> aligns_{};
  SeqSlot<LearningSnapshot> learning_;
};

// The file, written whole to `path`.tmp and renamed over `path` (a reader never sees half
// a file). Returns "" or what went wrong, with the path (errno's text).
std::string write_warm_state_file(const std::string& path, const WarmState& s);

struct WarmStateRead {
  std::optional<WarmState> state;
  std::string problem;  // why there is none: "" when the file is absent (a cold start)
};
WarmStateRead read_warm_state_file(const std::string& path);

// daemon.state.path resolved: the configured path, else $RUNTIME_DIRECTORY/state when
// systemd gives the unit a runtime directory (RuntimeDirectory=), else "" (no state).
std::string warm_state_path(const std::string& configured);

}  // namespace ftimu::io
