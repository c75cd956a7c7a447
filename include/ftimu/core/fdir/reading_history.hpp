// The compared readings of one IMU's latest frames, by its own stamps, read back at an
// earlier instant: how the IMUs are compared at one common instant once each one's
// clock lag is known (clock_lag.hpp; issue 18, item 4; docs/FDIR.md, "Clock lags").
//
// Each IMU's own sample nearest that instant, not an interpolation between two: a linear
// interpolation is a low-pass of the IMU read back (at a quarter period, a quarter of the
// previous sample mixed in) and not of the others, so it changes what of its vibration
// the comparison sees. Built and measured that way first, it turned the ANSFL DOTs'
// sub-period lags into 2 false faults in 78 healthy duplex runs and 3 in 52 triplex-ukf
// runs (0 before), in the sharpest manoeuvre of `straight-1111`. A frame other than the
// latest is read only once the lag is surely a whole period or more: below that the
// pairer's nearest-stamp choice stands. What such a shift removes is what the pairer
// cannot see: boards mounted together share the airframe's vibration, and two read 10 ms
// apart differ by what 10 ms of a 120 Hz vibration makes (its aliases near 0 Hz when
// the rotors pass a multiple of the sample rate). Fixed size, allocation-free: it runs
// on the daemon's voter thread.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/fdir/sensor.hpp"

namespace ftimu::detail {

class ReadingHistory {
 public:
  // 64 frames: 64 ms at 1 kHz, the largest lag apart that is removed (2 max_lag, 40 ms
  // at the default) plus a 100 Hz magnetometer's interval.
  static constexpr int kSize = 64;

  void clear() { count_ = 0; }
  // A frame's readings at its stamp (after the previous one's); `mag` null: none.
  void push(std::int64_t t_ns, const Vec3& accel, const Vec3& gyro, const Vec3* mag);
  int size() const { return count_; }
  // The frame (k back from the newest, 0: the newest) to read for the instant `t_ns`:
  // the newest while `surely_back_ns` (how far back t_ns is, less its uncertainty) is
  // less than its last interval; else the one whose stamp is nearest t_ns.
  int frame_for(std::int64_t t_ns, std::int64_t surely_back_ns) const;
  // Sensor s of frame k (accelerometer, gyro; the magnetometer: the reading nearest that
  // frame's stamp). False without any reading of s.
  bool at(Sensor s, int k, Vec3& out) const;
  // The magnetometer readings scaled by `factor` (a learned scale changed, mag_scale.hpp).
  void scale_mag(double factor);

 private:
  struct Entry {
    std::int64_t t_ns = 0;
    Vec3 accel = Vec3::Zero();
    Vec3 gyro = Vec3::Zero();
    Vec3 mag = Vec3::Zero();
    bool has_mag = false;
  };
  const Entry& back(int k) const {  // k = 0: the newest
    return entries_[static_cast<std::size_t>((head_ - 1 - k + 2 * kSize) % kSize)];
  }
  std::array<Entry, kSize> entries_{};
  int head_ = 0;  // where the next entry goes
  int count_ = 0;
};

}  // namespace ftimu::detail
