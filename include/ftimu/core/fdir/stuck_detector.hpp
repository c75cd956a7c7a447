// Exact repeats of one sensor's reading (paper section II, fault models Z and F:
// an axis that reads zero or holds its last value), with the run length a live
// axis reaches by chance learned per axis, so a part whose noise is below one
// LSB at rest is not called frozen. Fixed-size, allocation-free: it runs on the
// daemon's real-time voter thread.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu::detail {

// Why learned: a fine-resolution MEMS output carries several LSB of noise and
// never repeats a value bit for bit for a window; a coarse one does. A quiet gyro
// reported in whole mrad/s (MAVLink SCALED_IMU) or an accelerometer at ±16 g
// behind its digital low-pass has σ ≈ 0.5-0.7 LSB at rest, and then a run of
// 0.1 s (20 samples at 200 Hz) comes by chance about every 1.3 h (σ 0.7) to
// every 1.5 min (σ 0.5) per axis: an IMU isolated on the ground for nothing.
//
// How: the chance that a live run goes on once it has lasted kTailStart samples
// is, for quantised noise, the share of the most frequent code (the run sits on
// it), and it holds along the run: P(run ≥ n) ≈ r · q^(n − kTailStart), with r the
// share of samples that start such a run and q that chance. Both are counted on
// completed runs (exponential memory of kMemory samples), never on the run being
// judged nor on one that lasted kLearnWindows windows, so a part frozen from
// power-on has nothing to learn from and is caught after the window; a freeze that
// ends within kLearnWindows windows does lengthen it. An axis is frozen once
// its run lasts the configured window AND n reaches the length of chance
// kFalseRunRate. An axis whose runs go on with q ≥ kMaxCarryOn (noise well below
// one LSB) cannot tell a live value from a frozen one: it reports nothing, and the
// comparison of the IMUs (eqs. 24-35) is left to find such a fault.
class StuckDetector {
 public:
  static constexpr int kTailStart = 4;            // samples: from here a run is on one code
  static constexpr double kMemory = 4000.0;       // samples (20 s at 200 Hz)
  static constexpr double kFalseRunRate = 1e-11;  // per sample and axis (≈ 0.6 y at 200 Hz)
  static constexpr double kMaxCarryOn = 0.9;
  static constexpr double kPriorStops = 2.0;     // pseudo-count: few long runs say little
  static constexpr double kLearnWindows = 10.0;  // runs longer than this many windows: not learned

  // `window_s` (stuck_window, > 0) is the shortest run that is a fault; 0 disables.
  // True: some axis is stuck.
  bool update(const Vec3& v, std::int64_t t_ns, double window_s);
  // The samples a run needs on axis k, besides the window, to be a fault (0: none
  // beyond the window; a very large number: this axis cannot tell).
  int required_run(int k) const;
  void reset();  // forget the current runs (a gap), keep what was learned

 private:
  struct Axis {
    double last = 0.0;
    std::int64_t since_ns = -1;  // first sample of the current run of equal values
    int run = 0;                 // samples in that run
    double long_runs = 0.0;      // completed runs of ≥ kTailStart samples (decayed count)
    double carried = 0.0;        // their samples beyond kTailStart (decayed count)
  };
  void learn_end_of_run(Axis& a, std::int64_t t_ns, double window_s);
  std::array<Axis, 3> axis_{};
  double samples_ = 0.0;  // decayed count of samples learned from
  std::int64_t last_t_ns_ = -1;
};

}  // namespace ftimu::detail
