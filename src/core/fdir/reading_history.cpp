#include "ftimu/core/fdir/reading_history.hpp"

#include <cstdlib>

namespace ftimu::detail {

void ReadingHistory::push(std::int64_t t_ns, const Vec3& accel, const Vec3& gyro, const Vec3* mag) {
  Entry& e = entries_[static_cast<std::size_t>(head_)];
  e.t_ns = t_ns;
  e.accel = accel;
  e.gyro = gyro;
  e.has_mag = mag != nullptr;
  if (mag) e.mag = *mag;
  head_ = (head_ + 1) % kSize;
  if (count_ < kSize) ++count_;
}

int ReadingHistory::frame_for(std::int64_t t_ns, std::int64_t surely_back_ns) const {
  // Not surely a period back: the latest sample stays, as the pairer chose it.
  if (count_ < 2 || surely_back_ns < back(0).t_ns - back(1).t_ns) return 0;
  int best = 0;
  std::int64_t best_off = std::abs(back(0).t_ns - t_ns);
  for (int k = 1; k < count_; ++k) {
    const std::int64_t off = std::abs(back(k).t_ns - t_ns);
    if (off >= best_off) break;  // the stamps fall with k: past the nearest
    best = k;
    best_off = off;
  }
  return best;
}

bool ReadingHistory::at(Sensor s, int k, Vec3& out) const {
  if (k < 0 || k >= count_) return false;
  const Entry& f = back(k);
  if (s != Sensor::kMag) {
    out = s == Sensor::kAccel ? f.accel : f.gyro;
    return true;
  }
  // The magnetometer's samples are fewer (100 Hz beside 200 Hz frames): the one nearest
  // frame k's stamp, the later of two as near.
  const Entry* nearest = nullptr;
  for (int j = 0; j < count_; ++j) {
    const Entry& e = back(j);
    if (!e.has_mag) continue;
    if (!nearest || std::abs(e.t_ns - f.t_ns) < std::abs(nearest->t_ns - f.t_ns)) nearest = &e;
    if (e.t_ns <= f.t_ns) break;  // older ones are farther
  }
  if (!nearest) return false;
  out = nearest->mag;
  return true;
}

void ReadingHistory::scale_mag(double factor) {
  for (Entry& e : entries_) e.mag *= factor;
}

}  // namespace ftimu::detail
