// Sensor-level reconfiguration (sensor_feed.hpp; docs/FDIR.md, "Reconfiguration").
//
// The automata isolate sensors, not boards: a fault on IMU i's accelerometer is in the
// accelerometer automaton's faulty set only. Before, any isolated sensor took IMU i out
// of the output, so two faults on different sensors of different IMUs (IMU 1's
// accelerometer, IMU 2's magnetometer) left no valid output with a healthy gyro, a
// healthy accelerometer and a healthy magnetometer still on the airframe. Now:
//
// | isolated on IMU i      | filter i is fed                          | in the output          |
// |------------------------|------------------------------------------|------------------------|
// | gyro                   | (its gyro drives the prediction)         | no                     |
// | accelerometer          | a healthy IMU j's accelerometer          | yes, once it agrees    |
// | magnetometer           | a healthy IMU j's magnetometer, or none  | yes, once it agrees    |
// | link                   | —                                        | no                     |
//
// "Once it agrees": the filter ran on the faulty sensor until it was isolated, so it
// rejoins the output as any filter that comes back does (voter_rejoin.cpp). With no healthy
// accelerometer left there is no valid output; with no healthy magnetometer left the heading runs
// on the gyros, published as such.
#include <algorithm>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {
namespace {

using detail::at;

// The IMU whose sensor a feed names (i itself for its own), or a negative number for none.
int source_of(std::int8_t from, int i) {
  return from == SensorFeed::kOwn ? i : from;
}

}  // namespace

// The source of sensor `s` for IMU i's filter: its own while that is not isolated; else
// the current source while it stays healthy (two healthy sources are not alternated),
// else the first healthy one whose gyro is healthy too, else any healthy one; with none,
// no magnetometer at all, and the accelerometer its own (the output then has no healthy
// accelerometer to rest on: no valid output).
SensorFeed FaultTolerantVoter::feed_for(Sensor s, int i, const SensorFeed& current) const {
  const detail::SensorAutomaton& a = automata_[at(s)];
  if (!config_.reconfiguration.enabled || !a.faulty.contains(i)) return {};
  const detail::ImuChannel& ci = ch_[at(i)];
  ImuSet sources;
  for (int j = 0; j < imu_count_; ++j) {
    if (j == i || a.faulty.contains(j)) continue;
    const detail::ImuChannel& cj = ch_[at(j)];
    if (!cj.frame.estimate.initialized) continue;
    if (s == Sensor::kMag && !(cj.field_norm > 0.0 && ci.field_norm > 0.0)) continue;
    sources.insert(j);
  }
  sources &= link_healthy_imus();
  const ImuSet with_gyro = sources - automata_[at(Sensor::kGyro)].faulty;
  int j = -1;
  if (current.from >= 0 && sources.contains(current.from))
    j = current.from;
  else if (!with_gyro.empty())
    j = with_gyro.lowest();
  else if (!sources.empty())
    j = sources.lowest();
  SensorFeed f;
  if (j < 0) {
    if (s == Sensor::kMag) f.from = SensorFeed::kNone;
    return f;
  }
  const detail::ImuChannel& cj = ch_[at(j)];
  f.from = static_cast<std::int8_t>(j);
  if (ci.align_valid && cj.align_valid) f.rotation = (ci.align * cj.align.conjugate()).normalized();
  if (s == Sensor::kMag)
    f.gain = ci.field_norm * mag_scale_.gain(i) / (cj.field_norm * mag_scale_.gain(j));
  return f;
}

void FaultTolerantVoter::plan_feeds() {
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[at(i)];
    const FilterFeeds f{feed_for(Sensor::kAccel, i, c.feeds.accel),
                        feed_for(Sensor::kMag, i, c.feeds.mag), seed_for(i, c.feeds.seed)};
    // Seeded, the filter starts in the frame of its old alignment at its next sample.
    if (f.seed.generation != c.feeds.seed.generation) c.align_valid = true, c.reseed = false;
    if (c.align_valid) c.align_before_reset = false;
    c.feeds = f;
    out_.feeds[at(i)] = f;
  }
}

// A new seed (sensor_feed.hpp) for IMU i's filter when it re-initialised since its last
// frame while other filters made the last output, went on through this set (not
// re-initialised themselves: after both links were lost the last output is as old as
// the gap, and a seed from it is no better than a levelling, only not flagged
// `aligning`), and its alignment was learned before; or when the voter asks for one
// (ImuChannel::reseed); else the seed it has. Off with the reconfiguration.
FilterSeed FaultTolerantVoter::seed_for(int i, const FilterSeed& current) const {
  const detail::ImuChannel& c = ch_[at(i)];
  if (!config_.reconfiguration.enabled || !out_state_.valid ||
      !(c.reseed || (c.filter_reset_now && c.align_before_reset)))
    return current;
  // The others' attitudes as this step has them, each mapped to the blend: the output's
  // target. Not the published output, which carries the bumpless offset of the switch
  // that left this filter out, decaying towards the target: seeded there, the filter
  // parted from the others by that offset (0.03 rad within a second in the paper's
  // profile) and waited seconds to rejoin.
  std::array<Quat, kMaxImus> q;
  q.fill(Quat::Identity());
  std::array<double, kMaxImus> w{};
  double sigma = 0.0;
  bool others = false;
  for (int j = 0; j < imu_count_; ++j) {
    const detail::ImuChannel& cj = ch_[at(j)];
    if (j == i || !(out_state_.weight[at(j)] > 0.0) || !cj.present || cj.filter_reset_now ||
        !cj.align_valid)
      continue;
    others = true;
    q[at(j)] = (cj.frame.estimate.q * cj.align).normalized();
    w[at(j)] = out_state_.weight[at(j)];
    sigma = std::max(sigma, cj.frame.estimate.attitude_sigma);
  }
  if (!others) return current;
  FilterSeed s;
  s.generation = current.generation + 1;
  s.t_ns = t_ns_;
  s.q = (detail::weighted_mean(q, w, imu_count_) * c.align.conjugate()).normalized();
  s.sigma = sigma;
  return s;
}

// The IMUs whose filter may make the output: link healthy, gyro not isolated, and for
// the accelerometer and the magnetometer, the one that fed its last step healthy (its
// own, or another IMU's). Where that was another IMU's that is no longer healthy, the
// one its feeds now name will do: a lost source's last reading is one sample old, not
// faulty, and the filter takes the new feed at its next step. Never for its own sensor
// just isolated: that filter ran on it, and a caller may not apply the feeds at all. A
// magnetometer feed of none leaves the heading on the gyros (update_heading_aided); an
// accelerometer feed that missed its source for one step (a gyro-only step) is the
// planned one's. Off: healthy_imus().
ImuSet FaultTolerantVoter::filter_healthy_imus() const {
  if (!config_.reconfiguration.enabled) return healthy_imus();
  const ImuSet links = link_healthy_imus();
  const ImuSet accel_ok = links - automata_[at(Sensor::kAccel)].faulty;
  const ImuSet mag_ok = links - automata_[at(Sensor::kMag)].faulty;
  const ImuSet gyro_ok = links - automata_[at(Sensor::kGyro)].faulty;
  ImuSet h;
  for (int i = 0; i < imu_count_; ++i) {
    if (!gyro_ok.contains(i)) continue;
    const detail::ImuChannel& c = ch_[at(i)];
    auto healthy_accel = [&](std::int8_t from) {
      const int a = source_of(from, i);
      return a >= 0 && accel_ok.contains(a);
    };
    auto healthy_mag = [&](std::int8_t from) {
      const int m = source_of(from, i);
      return m < 0 || mag_ok.contains(m);  // none: heading on the gyros
    };
    const std::int8_t fed_accel =
        c.frame.fed.accel == SensorFeed::kNone ? c.feeds.accel.from : c.frame.fed.accel;
    if (!healthy_accel(fed_accel) && !(fed_accel >= 0 && healthy_accel(c.feeds.accel.from)))
      continue;
    const std::int8_t fed_mag = c.frame.fed.mag;
    if (!healthy_mag(fed_mag) && !(fed_mag >= 0 && healthy_mag(c.feeds.mag.from))) continue;
    h.insert(i);
  }
  return h;
}

// The heading is aided while a filter of the output (weight > 0) fuses a healthy
// magnetometer, its own or another IMU's, and does not reject its field as disturbed;
// else it runs on the gyros, since when. Every such filter rejecting its field is a
// disturbance that all the magnetometers see alike (issue 18, item 6: flying past steel),
// which no comparison between them shows and no isolation answers: mag_disturbed.
void FaultTolerantVoter::update_heading_aided(const std::array<double, kMaxImus>& w) {
  const ImuSet mag_ok = link_healthy_imus() - automata_[at(Sensor::kMag)].faulty;
  bool aided = false, fed = false;
  for (int i = 0; i < imu_count_; ++i) {
    if (!(w[at(i)] > 0.0)) continue;
    const int m = source_of(ch_[at(i)].frame.fed.mag, i);
    if (m < 0 || !mag_ok.contains(m) || !(ch_[at(m)].field_norm > 0.0)) continue;
    fed = true;
    // A filter that rejects the field it is fed runs its heading on its gyro meanwhile.
    aided = aided || ch_[at(i)].last_mag_use != MagUse::kRejected;
  }
  if (aided)
    heading_unaided_ns_ = -1;
  else if (heading_unaided_ns_ < 0)
    heading_unaided_ns_ = t_ns_;
  out_.heading_aided = aided;
  out_.heading_unaided_since_ns = heading_unaided_ns_;
  out_.mag_disturbed = fed && !aided;
}

}  // namespace ftimu
