// MAVLink parser: any byte stream, cut into two feed() calls at a point the input
// chooses (resync across chunks). Checks that chunking changes nothing, that the
// counters only grow and account for no more bytes than were fed, that every
// accepted frame re-encodes to a frame that parses back the same, and the units.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "ftimu/core/protocol/mavlink.hpp"
#include "fuzz_check.hpp"

using namespace ftimu;

namespace {

bool same_counters(const MavlinkCounters& a, const MavlinkCounters& b) {
  return a.frames_ok == b.frames_ok && a.crc_errors == b.crc_errors &&
         a.header_errors == b.header_errors && a.unknown_messages == b.unknown_messages &&
         a.resync_bytes == b.resync_bytes && a.sequence_gaps == b.sequence_gaps &&
         a.frames_lost == b.frames_lost;
}

bool not_less(const MavlinkCounters& a, const MavlinkCounters& b) {
  return a.frames_ok >= b.frames_ok && a.crc_errors >= b.crc_errors &&
         a.header_errors >= b.header_errors && a.unknown_messages >= b.unknown_messages &&
         a.resync_bytes >= b.resync_bytes && a.sequence_gaps >= b.sequence_gaps &&
         a.frames_lost >= b.frames_lost;
}

void check_accounting(const MavlinkParser& p, std::size_t fed) {
  const MavlinkCounters& c = p.counters();
  FUZZ_CHECK(p.pending() <= kMavlinkMaxFrame + 1);
  // Discarded and held bytes are bytes that were fed, each counted once.
  FUZZ_CHECK(c.resync_bytes + p.pending() <= fed);
  // Every good frame is at least a MAVLink 1 header and a CRC.
  FUZZ_CHECK(c.frames_ok * (kMavlinkHeaderV1 + 2) <= fed);
}

// An accepted frame, framed again by our encoder, must parse back to itself.
void check_reencode(const MavlinkFrame& f) {
  if (f.is_signed) return;  // the encoder writes unsigned frames only
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  const MavlinkHeader h{f.seq, f.sysid, f.compid, f.version};
  const std::size_t n =
      mavlink_encode_frame(h, f.msgid, std::span<const std::uint8_t>(f.payload.data(), f.len), buf);
  FUZZ_CHECK(n > 0);
  MavlinkParser p;
  int frames = 0;
  p.feed(std::span<const std::uint8_t>(buf.data(), n), [&](const MavlinkFrame& g) {
    ++frames;
    FUZZ_CHECK(g.msgid == f.msgid && g.sysid == f.sysid && g.compid == f.compid && g.seq == f.seq &&
               g.version == f.version);
    FUZZ_CHECK(g.payload == f.payload);
  });
  FUZZ_CHECK(frames == 1);
}

void check_reading(const MavlinkImuReading& r, std::int64_t t_ns) {
  FUZZ_CHECK(r.sample.t_ns == t_ns);
  // Integers scaled to SI: always finite. HIGHRES_IMU floats may be NaN on the
  // wire; the attitude filter drops those samples, but a magnetometer the
  // parser calls valid must be finite.
  if (r.kind != MavImuKind::highres) {
    FUZZ_CHECK(r.sample.accel.allFinite() && r.sample.gyro.allFinite());
  }
  if (r.sample.mag_valid) FUZZ_CHECK(r.sample.mag.allFinite());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // First byte: where to cut the rest, as a fraction of its length.
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const std::size_t cut = bytes.size() * data[0] / 255;
  const std::int64_t t1 = 1'000'000, t2 = 2'000'000;

  // All message kinds, any sysid/compid: nothing is filtered out.
  MavlinkImuStream split;
  std::vector<MavlinkImuReading> readings;
  auto keep = [&](const MavlinkImuReading& r) { readings.push_back(r); };
  split.feed(bytes.first(cut), t1, keep);
  const MavlinkCounters first = split.counters();
  const std::size_t first_readings = readings.size();
  for (const auto& r : readings) check_reading(r, t1);
  split.feed(bytes.subspan(cut), t2, keep);
  FUZZ_CHECK(not_less(split.counters(), first));
  FUZZ_CHECK(split.filtered_out() == 0);
  for (std::size_t i = first_readings; i < readings.size(); ++i) check_reading(readings[i], t2);

  // The same bytes in one piece, frame by frame.
  MavlinkParser whole;
  std::vector<MavlinkFrame> frames;
  whole.feed(bytes, [&](const MavlinkFrame& f) {
    check_reencode(f);
    frames.push_back(f);
  });
  check_accounting(whole, bytes.size());
  FUZZ_CHECK(same_counters(whole.counters(), split.counters()));
  std::size_t imu_frames = 0;
  for (const auto& f : frames) {
    if (auto r = to_imu_reading(f, t2)) {
      FUZZ_CHECK(imu_frames < readings.size());
      FUZZ_CHECK(readings[imu_frames].device_time_us == r->device_time_us);
      ++imu_frames;
    }
  }
  FUZZ_CHECK(imu_frames == readings.size());
  return 0;
}
