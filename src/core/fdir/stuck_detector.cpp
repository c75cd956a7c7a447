// The exact-repeat detector (stuck_detector.hpp): frozen and zeroed axes.
#include "ftimu/core/fdir/stuck_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu::detail {

void StuckDetector::reset() {
  for (Axis& a : axis_) {
    a.since_ns = -1;
    a.run = 0;
  }
}

// A completed run teaches the chance of a long live run. One that lasted beyond
// kLearnWindows windows is left out: a fault must not teach the detector that
// long repeats are normal (a part frozen from power-on never ends its run and is
// never learned from). Shorter runs past the window are learned: on a part far
// quieter than one LSB most live runs are that long, and only they say so.
void StuckDetector::learn_end_of_run(Axis& a, std::int64_t t_ns, double window_s) {
  if (a.since_ns < 0 || a.run < kTailStart) return;
  if (window_s > 0.0 && t_ns - a.since_ns > seconds_to_ns(kLearnWindows * window_s)) return;
  a.long_runs += 1.0;
  a.carried += static_cast<double>(a.run - kTailStart);
}

int StuckDetector::required_run(int k) const {
  const Axis& a = axis_[static_cast<std::size_t>(k)];
  if (a.long_runs <= 0.0 || samples_ <= 0.0) return 0;
  const double r = a.long_runs / samples_;
  if (r <= kFalseRunRate) return 0;
  const double q = a.carried / (a.carried + a.long_runs + kPriorStops);
  if (q >= kMaxCarryOn) return std::numeric_limits<int>::max();
  if (q <= 0.0) return kTailStart + 1;
  // r · q^(n − kTailStart) = kFalseRunRate
  const double n = kTailStart + std::log(kFalseRunRate / r) / std::log(q);
  return static_cast<int>(std::ceil(std::min(n, 1e9)));
}

bool StuckDetector::update(const Vec3& v, std::int64_t t_ns, double window_s) {
  // Samples missing for longer than the window (a lost link, a re-plugged IMU)
  // are no evidence of a frozen value: a coarsely quantised axis (0.15 µT per
  // step on common magnetometers) often reads the same value before and after
  // the gap. Only repeats over consecutive samples count.
  if (last_t_ns_ >= 0 && window_s > 0.0 && t_ns - last_t_ns_ > seconds_to_ns(window_s)) reset();
  last_t_ns_ = t_ns;
  constexpr double keep = 1.0 - 1.0 / kMemory;
  samples_ = samples_ * keep + 1.0;
  bool stuck = false;
  for (int k = 0; k < 3; ++k) {
    Axis& a = axis_[static_cast<std::size_t>(k)];
    a.long_runs *= keep;
    a.carried *= keep;
    // Bit-for-bit equality on purpose: only a frozen or zeroed axis, or a coarse
    // one by chance (learned above), repeats a value over many samples.
    if (a.since_ns >= 0 && v[k] == a.last) {
      if (a.run < std::numeric_limits<int>::max()) ++a.run;
    } else {
      learn_end_of_run(a, t_ns, window_s);
      a.since_ns = t_ns;
      a.run = 1;
    }
    a.last = v[k];
    if (window_s > 0.0 && t_ns - a.since_ns >= seconds_to_ns(window_s) && a.run >= required_run(k))
      stuck = true;
  }
  return stuck;
}

}  // namespace ftimu::detail
