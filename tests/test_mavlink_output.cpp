// MavlinkOutput, the pure part of the daemon's MAVLink output: which frames are
// due after each datagram (rates by sample and publish time), their sequence
// numbers and their fields, read back with our own MAVLink parser. The daemon
// test with an independent decoder is tests/node_mavlink (ctest).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "ftimu/core/protocol/mavlink_output.hpp"

using namespace ftimu;

namespace {

constexpr std::int64_t kMs = 1'000'000;

Datagram voted(std::int64_t t_ns, Datagram::SystemStatus status = Datagram::SystemStatus::ok) {
  Datagram d;
  d.status = status;
  d.sample_time_ns = t_ns;
  const double h = std::sqrt(0.5);
  d.q = {h, 0.0, 0.0, h};  // 90° yaw
  d.rates = {0.125, -0.25, 0.5};
  return d;
}

std::vector<MavlinkFrame> parse(const MavlinkFrames& f) {
  std::vector<MavlinkFrame> out;
  MavlinkParser p;
  for (std::size_t i = 0; i < f.count; ++i)
    p.feed(f.frame[i].wire(), [&](const MavlinkFrame& m) { out.push_back(m); });
  REQUIRE(p.counters().crc_errors == 0);
  REQUIRE(out.size() == f.count);
  return out;
}

// Attitude frames over `seconds` of samples at `sample_hz`, with publish time = sample time.
int attitudes_in(MavlinkOutput& out, double sample_hz, double seconds) {
  MavlinkFrames f;
  int n = 0;
  const auto steps = static_cast<int>(std::llround(sample_hz * seconds));
  for (int i = 0; i < steps; ++i) {
    const auto t = static_cast<std::int64_t>(std::llround(i * 1e9 / sample_hz));
    out.step(voted(t), t, f);
    for (std::size_t k = 0; k < f.count; ++k) n += f.frame[k].msgid == kMavMsgAttitudeQuaternion;
  }
  return n;
}

}  // namespace

TEST_CASE("mavlink output: the first datagram brings a heartbeat then the attitude",
          "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.sysid = 42;
  c.compid = 7;
  MavlinkOutput out(c);
  out.set_boot_time(1000 * kMs);
  MavlinkFrames f;
  REQUIRE(out.step(voted(1250 * kMs), 1251 * kMs, f) == 2);
  const std::vector<MavlinkFrame> m = parse(f);
  CHECK(m[0].msgid == kMavMsgHeartbeat);
  CHECK(m[1].msgid == kMavMsgAttitudeQuaternion);
  for (const MavlinkFrame& x : m) {
    CHECK(x.version == 2);
    CHECK(x.sysid == 42);
    CHECK(x.compid == 7);
  }
  const auto hb = decode_heartbeat(m[0]);
  REQUIRE(hb);
  CHECK(hb->type == kMavTypeGeneric);
  CHECK(hb->autopilot == kMavAutopilotInvalid);
  CHECK(hb->system_status == kMavStateActive);
  CHECK(hb->mavlink_version == 3);
  CHECK(hb->base_mode == 0);
  const auto a = decode_attitude_quaternion(m[1]);
  REQUIRE(a);
  CHECK(a->time_boot_ms == 250);             // sample time since boot, not publish time
  CHECK(a->q[0] == Approx(std::sqrt(0.5)));  // q1 = w
  CHECK(a->q[1] == 0.0f);
  CHECK(a->q[2] == 0.0f);
  CHECK(a->q[3] == Approx(std::sqrt(0.5)));
  CHECK(a->rollspeed == 0.125f);
  CHECK(a->pitchspeed == -0.25f);
  CHECK(a->yawspeed == 0.5f);
  CHECK(a->repr_offset_q == std::array<float, 4>{0, 0, 0, 0});
}

TEST_CASE("mavlink output: the attitude follows the configured rate by sample time",
          "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.heartbeat_rate = 1.0;
  c.rate = 50.0;
  MavlinkOutput every4th(c);
  CHECK(attitudes_in(every4th, 200.0, 10.0) == 500);
  c.rate = 60.0;  // not a divisor of 200: the fixed schedule keeps the mean exact
  MavlinkOutput sixty(c);
  CHECK(std::abs(attitudes_in(sixty, 200.0, 10.0) - 600) <= 1);
  c.rate = 1000.0;  // above the sample rate: one per sample, never more
  MavlinkOutput all(c);
  CHECK(attitudes_in(all, 200.0, 10.0) == 2000);
}

TEST_CASE("mavlink output: sample time jitter does not lower the attitude rate",
          "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.rate = 50.0;
  MavlinkOutput out(c);
  MavlinkFrames f;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    // 200 Hz, each sample up to ±1 ms off its slot (arrival stamps over USB).
    const std::int64_t t = i * 5 * kMs + ((i * 37) % 11 - 5) * 200'000;
    out.step(voted(t), t, f);
    for (std::size_t k = 0; k < f.count; ++k) n += f.frame[k].msgid == kMavMsgAttitudeQuaternion;
  }
  CHECK(std::abs(n - 500) <= 1);
}

TEST_CASE("mavlink output: no attitude without a valid output or a new sample",
          "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.rate = 1000.0;
  c.heartbeat_rate = 10.0;
  MavlinkOutput out(c);
  MavlinkFrames f;
  out.step(voted(0), 0, f);
  REQUIRE(f.count == 2);
  // The idle datagram repeats the last sample with status "no valid output".
  Datagram idle = voted(0, Datagram::SystemStatus::no_valid_output);
  CHECK(out.step(idle, 50 * kMs, f) == 0);
  CHECK(out.step(idle, 100 * kMs, f) == 1);  // the heartbeat goes on, on publish time
  REQUIRE(f.frame[0].msgid == kMavMsgHeartbeat);
  CHECK(decode_heartbeat(parse(f)[0])->system_status == kMavStateEmergency);
  // The same voted sample twice (never happens, but one sample is one frame at most).
  CHECK(out.step(voted(200 * kMs), 200 * kMs, f) == 2);
  CHECK(out.step(voted(200 * kMs), 200 * kMs, f) == 0);
  CHECK(out.step(voted(201 * kMs), 201 * kMs, f) == 1);
}

TEST_CASE("mavlink output: heartbeats at their rate by publish time", "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.heartbeat_rate = 2.0;
  MavlinkOutput out(c);
  MavlinkFrames f;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {  // 10 s at 200 Hz
    out.step(voted(i * 5 * kMs), i * 5 * kMs, f);
    for (std::size_t k = 0; k < f.count; ++k) n += f.frame[k].msgid == kMavMsgHeartbeat;
  }
  CHECK(n == 20);
}

TEST_CASE("mavlink output: voter status maps to MAV_STATE", "[mavlink_output]") {
  CHECK(mav_state(Datagram::SystemStatus::ok) == kMavStateActive);
  CHECK(mav_state(Datagram::SystemStatus::degraded) == kMavStateCritical);
  CHECK(mav_state(Datagram::SystemStatus::no_valid_output) == kMavStateEmergency);
  MavlinkOutput out(MavlinkOutputConfig{});
  MavlinkFrames f;
  out.step(voted(0, Datagram::SystemStatus::degraded), 0, f);
  CHECK(decode_heartbeat(parse(f)[0])->system_status == kMavStateCritical);
}

TEST_CASE("mavlink output: every frame takes the next sequence number, wrapping at 256",
          "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.rate = 1000.0;
  c.heartbeat_rate = 10.0;
  MavlinkOutput out(c);
  MavlinkFrames f;
  int expected = 0;
  int frames = 0;
  for (int i = 0; i < 400; ++i) {
    out.step(voted(i * 5 * kMs), i * 5 * kMs, f);
    for (const MavlinkFrame& m : parse(f)) {
      CHECK(m.seq == (expected & 0xFF));
      ++expected;
      ++frames;
    }
  }
  CHECK(frames == 400 + 20);  // every sample, and a heartbeat every 100 ms
}

TEST_CASE("mavlink output: MAVLink 1 frames carry the base fields only", "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.version = 1;
  MavlinkOutput out(c);
  MavlinkFrames f;
  REQUIRE(out.step(voted(0), 0, f) == 2);
  const std::vector<MavlinkFrame> m = parse(f);
  CHECK(m[0].version == 1);
  CHECK(m[1].version == 1);
  CHECK(m[1].len == 32);  // ATTITUDE_QUATERNION without repr_offset_q
  CHECK(decode_attitude_quaternion(m[1])->q[0] == Approx(std::sqrt(0.5)));
}

TEST_CASE("mavlink output: step allocates nothing", "[mavlink_output]") {
  MavlinkOutputConfig c;
  c.rate = 1000.0;
  c.heartbeat_rate = 10.0;
  MavlinkOutput out(c);
  MavlinkFrames f;
  const Datagram d = voted(0);
  const std::uint64_t before = test::allocation_count();
  std::size_t frames = 0;
  for (int i = 0; i < 1000; ++i) {
    Datagram x = d;
    x.sample_time_ns = i * 5 * kMs;
    frames += out.step(x, x.sample_time_ns, f);
  }
  CHECK(test::allocation_count() == before);
  CHECK(frames == 1050);
}
