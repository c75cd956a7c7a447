// Synthetic frames for the voter's unit tests: level, still IMUs at 200 Hz with a
// little deterministic noise (a live sensor never repeats a value bit for bit), and
// a-priori predictions equal to the noise-free readings. Faults are added by
// editing the frames before step().
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu::test {

class VoterHarness {
 public:
  static constexpr std::int64_t kPeriod = 5'000'000;  // 200 Hz
  explicit VoterHarness(int imus, VoteMode mode, const FdirConfig& cfg = {})
      : n_(imus), voter_(imus, mode, cfg) {
    for (int i = 0; i < kMaxImus; ++i) {
      ImuFrame& f = frames_[static_cast<std::size_t>(i)];
      f.imu = static_cast<std::uint8_t>(i);
      f.estimate.initialized = true;
      f.estimate.mag_reference = field();
    }
  }
  static Vec3 field() { return Vec3(24.0, 0.0, 41.569); }  // µT, 48 µT at 60° dip
  static Vec3 gravity() { return Vec3(0.0, 0.0, -9.80665); }

  // Fills the frames of the next period with healthy readings.
  void prepare() {
    t_ += kPeriod;
    for (int i = 0; i < n_; ++i) {
      ImuFrame& f = frames_[static_cast<std::size_t>(i)];
      f.sample.t_ns = t_;
      f.sample.accel = gravity() + noise(0.02);
      f.sample.gyro = noise(0.002);
      f.sample.mag_valid = true;
      f.sample.mag = field() + noise(0.2);
      f.estimate.t_ns = t_;
      f.estimate.accel_predicted = gravity();
      f.estimate.mag_predicted = field();
      f.estimate.q = Quat::Identity();
      f.estimate.rate = f.sample.gyro;
      present_[static_cast<std::size_t>(i)] = true;
    }
  }
  ImuFrame& frame(int i) { return frames_[static_cast<std::size_t>(i)]; }
  void drop(int i) { present_[static_cast<std::size_t>(i)] = false; }

  const VotedAttitude& step() {
    AlignedFrames set;
    set.t_ns = t_;
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      set.frame[k] = present_[k] ? &frames_[k] : nullptr;
      set.missed[k] = present_[k] ? 0 : 1;  // one rate for all: absent is one missed sample
    }
    const VotedAttitude& v = voter_.step(set);
    for (const MonitorEvent& e : voter_.events()) log_.push_back(e);
    return v;
  }
  // Healthy periods for `seconds`, each passed through `edit` before the step.
  template <class F>
  const VotedAttitude& run(double seconds, F&& edit) {
    const int steps = static_cast<int>(seconds * 200.0 + 0.5);
    const VotedAttitude* v = nullptr;
    for (int k = 0; k < steps; ++k) {
      prepare();
      edit(*this);
      v = &step();
    }
    return *v;
  }
  const VotedAttitude& run(double seconds) {
    return run(seconds, [](VoterHarness&) {});
  }
  double t() const { return ns_to_seconds(t_); }
  FaultTolerantVoter& voter() { return voter_; }
  const std::vector<MonitorEvent>& log() const { return log_; }
  // The first logged transition of `s` into `to`, or null.
  const MonitorEvent* find(Sensor s, MonitorState to) const {
    for (const MonitorEvent& e : log_)
      if (e.sensor == s && e.to == to) return &e;
    return nullptr;
  }
  // The first transition of automaton `s` into Fault with 1-based `imu` isolated.
  const MonitorEvent* find_fault(Sensor s, int imu) const {
    for (const MonitorEvent& e : log_)
      if (e.sensor == s && e.to == MonitorState::kFault && e.faulty.contains(imu - 1)) return &e;
    return nullptr;
  }

 private:
  Vec3 noise(double sigma) {
    auto u = [this] {
      state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state_ >> 11) * 0x1.0p-53 - 0.5;
    };
    return Vec3(u(), u(), u()) * (sigma * 3.46);  // uniform with standard deviation sigma
  }
  int n_;
  FaultTolerantVoter voter_;
  std::array<ImuFrame, kMaxImus> frames_{};
  std::array<bool, kMaxImus> present_{};
  std::int64_t t_ = 0;
  std::uint64_t state_ = 12345;
  std::vector<MonitorEvent> log_;
};

}  // namespace ftimu::test
