// The persistence windows of eqs. 24-35 and the exact-repeat detector.
#include "ftimu/core/voter_detail.hpp"

namespace ftimu::detail {

bool Persistence::update(bool cond, std::int64_t t_ns, double window_s) {
  if (!cond) {
    since_ns = -1;
    return false;
  }
  if (since_ns < 0) since_ns = t_ns;
  return t_ns - since_ns >= seconds_to_ns(window_s);
}

bool StuckDetector::update(const Vec3& v, std::int64_t t_ns, double window_s) {
  // Samples missing for longer than the window (a lost link, a re-plugged IMU)
  // are no evidence of a frozen value: a coarsely quantised axis (0.15 µT per
  // step on common magnetometers) often reads the same value before and after
  // the gap. Only repeats over consecutive samples count.
  if (last_t_ns >= 0 && window_s > 0.0 && t_ns - last_t_ns > seconds_to_ns(window_s)) reset();
  last_t_ns = t_ns;
  bool stuck = false;
  for (int k = 0; k < 3; ++k) {
    auto& s = since[static_cast<std::size_t>(k)];
    // Bit-for-bit equality on purpose: quantised noise of a live sensor never
    // repeats a value for tens of samples; a frozen or zeroed axis always does.
    if (s >= 0 && v[k] == last[k]) {
      if (window_s > 0.0 && t_ns - s >= seconds_to_ns(window_s)) stuck = true;
    } else {
      s = t_ns;
    }
  }
  last = v;
  return stuck;
}

}  // namespace ftimu::detail
