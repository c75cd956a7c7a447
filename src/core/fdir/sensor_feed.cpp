#include "ftimu/core/fdir/sensor_feed.hpp"

namespace ftimu {

void note_source(SourceSample& slot, const ImuSample& s) {
  slot.accel_t_ns = s.t_ns;
  slot.accel = s.accel;
  if (s.mag_valid) {
    slot.mag_t_ns = s.t_ns;
    slot.mag = s.mag;
  }
}

ImuSample SensorFeeder::feed(const ImuSample& own, const FilterFeeds& feeds,
                             std::span<const SourceSample> latest, double max_source_age_s,
                             FedFrom& fed) {
  fed = {};
  ImuSample s = own;
  const std::int64_t max_age = seconds_to_ns(max_source_age_s);
  auto source = [&](const SensorFeed& f) -> const SourceSample* {
    if (f.from < 0 || static_cast<std::size_t>(f.from) >= latest.size()) return nullptr;
    return &latest[static_cast<std::size_t>(f.from)];
  };
  auto fresh = [&](std::int64_t t) {
    return t != SourceSample::kNever && own.t_ns - t <= max_age && t <= own.t_ns + max_age;
  };
  if (!feeds.accel.own()) {
    const SourceSample* src = source(feeds.accel);
    if (src && fresh(src->accel_t_ns)) {
      s.accel = feeds.accel.rotation * src->accel;
      fed.accel = feeds.accel.from;
    } else {
      // No fresh reading of a healthy accelerometer: a gyro-only step (the filter skips
      // the accelerometer's update for a non-finite one), not the isolated one's.
      s.accel.setConstant(std::numeric_limits<double>::quiet_NaN());
      fed.accel = SensorFeed::kNone;
    }
  }
  if (!feeds.mag.own()) {
    const SourceSample* src = source(feeds.mag);
    s.mag_valid = false;
    fed.mag = SensorFeed::kNone;
    // The source IMU streams: fed from it, with a field sample when it has a new one
    // (magnetometers run slower than the gyro).
    if (src && fresh(src->accel_t_ns)) {
      fed.mag = feeds.mag.from;
      if (fresh(src->mag_t_ns) && src->mag_t_ns > last_mag_t_ns_) {
        s.mag = feeds.mag.gain * (feeds.mag.rotation * src->mag);
        s.mag_valid = true;
        last_mag_t_ns_ = src->mag_t_ns;
      }
    }
  }
  return s;
}

}  // namespace ftimu
