// Native COBS frame decoder: any byte stream, cut into two feed() calls at a
// point the input chooses. Checks that chunking changes nothing, that the
// counters only grow and account for no more bytes than were fed, that a decoded
// frame re-encodes to one that decodes the same, and that a magnetometer the
// decoder calls valid is finite.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "ftimu/core/protocol/native_frame.hpp"
#include "fuzz_check.hpp"

using namespace ftimu;

namespace {

std::uint64_t total(const NativeCounters& c) {
  return c.frames_ok + c.crc_errors + c.format_errors + c.unknown_messages;
}

bool not_less(const NativeCounters& a, const NativeCounters& b) {
  return a.frames_ok >= b.frames_ok && a.crc_errors >= b.crc_errors &&
         a.format_errors >= b.format_errors && a.unknown_messages >= b.unknown_messages &&
         a.resync_bytes >= b.resync_bytes && a.sequence_gaps >= b.sequence_gaps &&
         a.frames_lost >= b.frames_lost;
}

// Equal as doubles, NaN equal to NaN (the wire floats go through double and back).
bool same(const Vec3& a, const Vec3& b) {
  for (int i = 0; i < 3; ++i) {
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  }
  return true;
}

bool same(const NativeImuFrame& a, const NativeImuFrame& b) {
  return a.seq == b.seq && a.device_time_us == b.device_time_us && a.sample.t_ns == b.sample.t_ns &&
         a.sample.mag_valid == b.sample.mag_valid && same(a.sample.accel, b.sample.accel) &&
         same(a.sample.gyro, b.sample.gyro) &&
         (!a.sample.mag_valid || same(a.sample.mag, b.sample.mag));
}

void check_frame(const NativeImuFrame& f, std::int64_t t_ns) {
  FUZZ_CHECK(f.sample.t_ns == t_ns);
  if (f.sample.mag_valid) FUZZ_CHECK(f.sample.mag.allFinite());
  std::array<std::uint8_t, kNativeWireSize> wire{};
  native_encode(f, wire);
  NativeFrameDecoder d;
  int n = 0;
  d.feed(wire, t_ns, [&](const NativeImuFrame& g) {
    ++n;
    FUZZ_CHECK(same(f, g));
  });
  FUZZ_CHECK(n == 1 && d.counters().frames_ok == 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const std::size_t cut = bytes.size() * data[0] / 255;
  const std::int64_t t1 = 1'000'000, t2 = 2'000'000;

  NativeFrameDecoder split;
  std::vector<NativeImuFrame> frames;
  split.feed(bytes.first(cut), t1, [&](const NativeImuFrame& f) {
    check_frame(f, t1);
    frames.push_back(f);
  });
  const NativeCounters first = split.counters();
  split.feed(bytes.subspan(cut), t2, [&](const NativeImuFrame& f) {
    check_frame(f, t2);
    frames.push_back(f);
  });
  const NativeCounters& c = split.counters();
  FUZZ_CHECK(not_less(c, first));
  FUZZ_CHECK(c.frames_ok == frames.size());
  // A good frame is 52 bytes and its delimiter; discarded bytes were all fed.
  FUZZ_CHECK(c.frames_ok * kNativeWireSize + c.resync_bytes <= bytes.size());
  // Each packet closed is one delimiter.
  FUZZ_CHECK(total(c) <= bytes.size());

  // In one piece: the same frames (but all stamped t2) and the same counters.
  NativeFrameDecoder whole;
  std::size_t i = 0;
  whole.feed(bytes, t2, [&](const NativeImuFrame& f) {
    FUZZ_CHECK(i < frames.size());
    NativeImuFrame expect = frames[i++];
    expect.sample.t_ns = t2;
    FUZZ_CHECK(same(f, expect));
  });
  FUZZ_CHECK(i == frames.size());
  const NativeCounters& w = whole.counters();
  FUZZ_CHECK(w.frames_ok == c.frames_ok && w.crc_errors == c.crc_errors &&
             w.format_errors == c.format_errors && w.unknown_messages == c.unknown_messages &&
             w.resync_bytes == c.resync_bytes && w.sequence_gaps == c.sequence_gaps &&
             w.frames_lost == c.frames_lost);
  return 0;
}
