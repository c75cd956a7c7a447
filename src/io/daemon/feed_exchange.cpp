#include "ftimu/io/daemon/feed_exchange.hpp"

namespace ftimu::io {
namespace {

constexpr std::size_t at(int i) {
  return static_cast<std::size_t>(i);
}

}  // namespace

void FeedExchange::publish_source(int i, const ImuSample& s) {
  SourceSample& own = own_[at(i)];
  note_source(own, s);
  PlainSource p{own.accel_t_ns, own.mag_t_ns, {}, {}};
  for (int k = 0; k < 3; ++k) p.accel[k] = own.accel[k], p.mag[k] = own.mag[k];
  sources_[at(i)].store(p);
}

void FeedExchange::read_source(int j, SourceSample& out) const {
  PlainSource p;
  if (!sources_[at(j)].load(p)) return;
  out.accel_t_ns = p.accel_t_ns;
  out.mag_t_ns = p.mag_t_ns;
  out.accel = Vec3(p.accel[0], p.accel[1], p.accel[2]);
  out.mag = Vec3(p.mag[0], p.mag[1], p.mag[2]);
}

void FeedExchange::publish_feeds(const std::array<FilterFeeds, kMaxImus>& feeds,
                                 double max_source_age_s) {
  auto plain = [](const SensorFeed& f) {
    return PlainFeed{
        {f.rotation.w(), f.rotation.x(), f.rotation.y(), f.rotation.z()}, f.gain, f.from};
  };
  for (int i = 0; i < kMaxImus; ++i) {
    if (feeds[at(i)] == written_[at(i)] && max_source_age_s == written_age_s_) continue;
    const FilterSeed& s = feeds[at(i)].seed;
    const PlainSeed seed{s.t_ns, {s.q.w(), s.q.x(), s.q.y(), s.q.z()}, s.generation};
    feeds_[at(i)].store(
        PlainFeeds{plain(feeds[at(i)].accel), plain(feeds[at(i)].mag), seed, max_source_age_s});
    written_[at(i)] = feeds[at(i)];
  }
  written_age_s_ = max_source_age_s;
}

bool FeedExchange::take_feeds(int i, std::uint32_t& version, FilterFeeds& feeds,
                              double& max_age_s) const {
  const SeqSlot<PlainFeeds>& slot = feeds_[at(i)];
  const std::uint32_t v = slot.version();
  if (v == version) return false;
  PlainFeeds p;
  if (!slot.load(p)) return false;  // being written: the next sample takes it
  auto feed = [](const PlainFeed& f) {
    SensorFeed s;
    s.from = f.from;
    s.rotation = Quat(f.rotation[0], f.rotation[1], f.rotation[2], f.rotation[3]);
    s.gain = f.gain;
    return s;
  };
  feeds.accel = feed(p.accel);
  feeds.mag = feed(p.mag);
  feeds.seed.t_ns = p.seed.t_ns;
  feeds.seed.q = Quat(p.seed.q[0], p.seed.q[1], p.seed.q[2], p.seed.q[3]);
  feeds.seed.generation = p.seed.generation;
  max_age_s = p.max_age_s;
  version = v;
  return true;
}

}  // namespace ftimu::io
