// ftimud end to end on this machine: the emulator streams simulated IMUs into
// pseudo-terminals, the daemon (in-process, its real threads) reads them, a
// loopback subscriber receives the datagrams. Real time where the filters'
// time stamps matter (the daemon stamps frames on arrival), faster elsewhere.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <random>

#include "daemon_harness.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/replay.hpp"

using namespace ftimu;
using ftimu::test::DaemonHarness;
using ftimu::test::Received;

namespace {

constexpr double kDeg = 57.29577951308232;

sim::Scenario scenario(double duration, std::uint64_t seed = 3) {
  sim::Scenario s;
  s.duration = duration;
  s.seed = seed;
  return s;
}

double angle_between(const std::array<double, 4>& a, const Quat& b) {
  const double dot = std::abs(a[0] * b.w() + a[1] * b.x() + a[2] * b.y() + a[3] * b.z());
  return 2.0 * std::acos(std::min(1.0, dot));
}

// ftimu-replay on the same samples: the flight written as IMU logs, replayed in
// `mode`. Returns the voted attitude by log time in µs.
std::map<std::int64_t, Quat> replay(const DaemonHarness& h, VoteMode mode) {
  sim::Flight flight(h.scenario());
  std::vector<std::unique_ptr<io::ImuLogWriter>> writers;
  std::vector<std::string> paths;
  for (int i = 0; i < flight.imu_count(); ++i) {
    paths.push_back(h.dir().file("log" + std::to_string(i + 1) + ".csv"));
    writers.push_back(std::make_unique<io::ImuLogWriter>(paths.back()));
  }
  sim::FlightStep step;
  while (flight.next(step))
    for (int i = 0; i < flight.imu_count(); ++i)
      if (step.imu[static_cast<std::size_t>(i)])
        writers[static_cast<std::size_t>(i)]->write(*step.imu[static_cast<std::size_t>(i)]);
  for (auto& w : writers) w->commit();
  io::ReplayOptions o;
  o.config = h.config();
  o.imu_paths = paths;
  o.out_path = h.dir().file("voted.csv");
  o.mode = mode;
  io::run_replay(o);
  std::map<std::int64_t, Quat> out;
  for (const io::AttitudeRow& r : io::read_attitude_log(o.out_path))
    out[std::llround(r.t * 1e6)] = r.q;
  return out;
}

struct Comparison {
  double worst_deg = 0.0;
  double worst_t = 0.0;  // s, flight time of the worst sample
  std::size_t compared = 0;
};

// Compares from `from_s` on, leaving out [skip_from, skip_to): the half second in
// which a fault is being isolated, where the decision time differs by a sample or
// two between arrival-time stamps (daemon) and log times (replay).
Comparison compare(const DaemonHarness& h, const std::vector<Received>& rx,
                   const std::map<std::int64_t, Quat>& ref, double from_s, double skip_from = -1,
                   double skip_to = -1) {
  Comparison c;
  sim::Flight timing(h.scenario());
  for (const Received& r : rx) {
    if (r.d.status == Datagram::SystemStatus::no_valid_output) continue;
    const std::int64_t k = h.step_of(r.d);
    if (k < 0) continue;
    const std::int64_t t_us = timing.time_ns(k) / 1000;
    if (t_us < from_s * 1e6 || (t_us >= skip_from * 1e6 && t_us < skip_to * 1e6)) continue;
    const auto it = ref.find(t_us);
    if (it == ref.end()) continue;
    const double a = angle_between(r.d.q, it->second) * kDeg;
    if (a > c.worst_deg) {
      c.worst_deg = a;
      c.worst_t = static_cast<double>(t_us) * 1e-6;
    }
    ++c.compared;
  }
  return c;
}

// A timeline of the output (every 50th datagram), shown when a check fails.
std::string timeline(const DaemonHarness& h, const std::vector<Received>& rx) {
  std::string out;
  sim::Flight timing(h.scenario());
  char buf[200];
  for (std::size_t i = 0; i < rx.size(); i += 50) {
    const Datagram& d = rx[i].d;
    const std::int64_t k = h.step_of(d);
    std::snprintf(buf, sizeof buf,
                  "k %4lld status %d src %d faulty %d states %d%d%d%d present %d%d%d healthy "
                  "%d%d%d rpy %.1f %.1f %.1f\n",
                  static_cast<long long>(k), static_cast<int>(d.status), static_cast<int>(d.source),
                  d.faulty_mask, static_cast<int>(d.accel_state), static_cast<int>(d.gyro_state),
                  static_cast<int>(d.mag_state), static_cast<int>(d.link_state), d.imu[0].present,
                  d.imu[1].present, d.imu[2].present, d.imu[0].healthy, d.imu[1].healthy,
                  d.imu[2].healthy, d.euler[0] * kDeg, d.euler[1] * kDeg, d.euler[2] * kDeg);
    out += buf;
  }
  return out;
}

// A 4 s flight at 200 Hz with one fault scheduled at t = 2 s, streamed in real time.
// The daemon's output must match ftimu-replay in the same mode (after the first
// zero-rate update and outside the half second of isolation), name no IMU before the fault, and in
// the last half second carry the isolation on every datagram (`isolated` says what that looks
// like).
void fault_case(VoteMode mode, ImuProtocol protocol, sim::Scenario s,
                const std::function<bool(const Datagram&)>& isolated) {
  DaemonHarness h(mode, protocol, s);
  const io::EmulatorStats st = h.run(1.0);
  const std::vector<Received> rx = h.received();
  INFO(timeline(h, rx) << h.daemon().stats_line() << "\npair rejected "
                       << h.daemon().voter().pair_rejected.load());
  REQUIRE(st.steps == 801);  // t = 0 .. 4 s inclusive
  // One datagram per set (UDP on loopback does not lose at this rate).
  CHECK(rx.size() >= 760);  // ~one per set; a loaded machine may merge a few late ones

  const auto ref = replay(h, mode);
  // From 1.1 s: the first zero-rate update (at 1.0 s, the second still window) turns the
  // attitude by the bias it learns at once (1.5° in these flights), at a window boundary
  // that the daemon's arrival-time stamps can put one sample from the log's.
  const Comparison c = compare(h, rx, ref, 1.1, 2.0, 2.5);
  INFO("compared " << c.compared << ", worst " << c.worst_deg << " deg at t = " << c.worst_t
                   << " s");
  CHECK(c.compared > 440);  // 2.4 s at 200 Hz compared
  CHECK(c.worst_deg < 1.0);

  sim::Flight timing(h.scenario());
  bool false_alarm = false;
  int declared = 0;
  for (const Received& r : rx) {
    const std::int64_t k = h.step_of(r.d);
    if (k < 0) continue;
    const double t = ns_to_seconds(timing.time_ns(k));
    if (t < 2.0 && r.d.faulty_mask != 0) false_alarm = true;
    if (t > 3.5) declared += isolated(r.d);
  }
  CHECK_FALSE(false_alarm);
  CHECK(declared > 80);  // the last half second: every datagram says so
  REQUIRE(!rx.empty());
  for (int i = 0; i < h.daemon().imu_count(); ++i) CHECK(rx.back().d.imu[i].frames == 801);
  CHECK(rx.back().d.imu_count == h.daemon().imu_count());
  CHECK(h.stop_time() < std::chrono::seconds(1));
}

}  // namespace

TEST_CASE("daemon e2e: duplex matches ftimu-replay and isolates a gyro fault on IMU 2",
          "[daemon_e2e]") {
  sim::Scenario s = scenario(4.0);
  s.faults.push_back(sim::parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=2,value=0.5"));
  fault_case(VoteMode::kDuplex, ImuProtocol::kMavlink, s, [](const Datagram& d) {
    return d.faulty_mask == 0x2 && d.gyro_state == Datagram::AutomatonState::fault_on_imu_2 &&
           d.source == Datagram::Source::imu1;
  });
}

TEST_CASE(
    "daemon e2e: a closed link is a link fault and output goes on, reopened it is re-admitted",
    "[daemon_e2e]") {
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(6.0));
  // Unplug IMU 2 at t = 1.5 s, plug it back (a new pty behind the same path) at 2.5 s.
  const io::EmulatorStats st = h.run(1.0, [&](io::EmuStep& step) {
    if (step.k == 300) h.link(1).unplug();
    if (step.k == 500) h.link(1).replug();
  });
  const std::vector<Received> rx = h.received();
  INFO(timeline(h, rx) << h.daemon().stats_line() << "\npair rejected "
                       << h.daemon().voter().pair_rejected.load());
  REQUIRE(st.steps == 1201);
  sim::Flight timing(h.scenario());
  int in_gap = 0, gap_fault = 0, absent = 0, readmitted = 0;
  for (const Received& r : rx) {
    const std::int64_t k = h.step_of(r.d);
    if (k < 0) continue;
    const double t = ns_to_seconds(timing.time_ns(k));
    if (t >= 1.7 && t < 2.45) {
      ++in_gap;
      gap_fault += (r.d.faulty_mask & 0x2) != 0 &&
                   r.d.link_state == Datagram::AutomatonState::fault_on_imu_2 &&
                   r.d.source == Datagram::Source::imu1 &&
                   r.d.status != Datagram::SystemStatus::no_valid_output;
      absent += !r.d.imu[1].present;
    }
    if (t > 5.5) readmitted += r.d.faulty_mask == 0 && r.d.imu[1].present && r.d.imu[1].healthy;
  }
  INFO("gap datagrams " << in_gap << ", link fault in " << gap_fault << ", absent in " << absent
                        << ", re-admitted at the end in " << readmitted);
  CHECK(in_gap >= 140);  // 0.75 s at 200 Hz = 150: full rate from IMU 1 alone
  CHECK(gap_fault >= in_gap - 2);
  CHECK(absent >= in_gap - 2);
  CHECK(readmitted >= 90);  // the last half second
  CHECK(h.daemon().link(1).losses.load() == 1);
  CHECK(h.daemon().link(1).opens.load() == 2);
  // The log line names the device as well as the IMU.
  CHECK(h.log_text().find("imu 2 (" + h.config().daemon.devices[1].path + ") link lost") !=
        std::string::npos);
}

namespace {

// Garbage between frames and corrupted frames on IMU 1; IMU 2 clean.
void garbage_run(ImuProtocol protocol) {
  DaemonHarness h(VoteMode::kDuplex, protocol, scenario(2.0));
  // Played at 2x: the frames arrive at 400 Hz, and pairing and timing follow.
  h.config().daemon.sample_rate = 400.0;
  std::mt19937 rng(42);
  std::uint64_t good = 0, corrupted = 0, garbage_bytes = 0;
  const io::EmulatorStats st = h.run(2.0, [&](io::EmuStep& step) {
    auto& b = step.bytes[0];
    std::size_t& n = step.len[0];
    if (n == 0) return;
    if (step.k % 11 == 5) {  // one flipped bit: CRC error (or a broken COBS block)
      b[n / 2] ^= 0x10;
      ++corrupted;
    } else {
      ++good;
    }
    if (step.k % 7 == 3) {  // random bytes in front of the frame, STX and 0x00 included
      const std::size_t g = 1 + rng() % 120;
      std::memmove(b.data() + g, b.data(), n);
      for (std::size_t i = 0; i < g; ++i) b[i] = static_cast<std::uint8_t>(rng());
      if (step.k % 21 == 3) b[0] = protocol == ImuProtocol::kMavlink ? kMavlinkStxV2 : 0x00;
      n += g;
      garbage_bytes += g;
    }
    if (step.k % 50 == 20) {  // half a frame, cut off, then the next whole one
      const std::size_t half = n / 2;
      std::memmove(b.data() + half, b.data(), n);
      n += half;
    }
  });
  REQUIRE(st.steps == 401);
  const io::ImuLinkStatus& l1 = h.daemon().link(0);
  const io::ImuLinkStatus& l2 = h.daemon().link(1);
  INFO("good " << good << " corrupted " << corrupted << " garbage bytes " << garbage_bytes
               << "; daemon: frames " << l1.frames.load() << " crc " << l1.crc_errors.load()
               << " format " << l1.format_errors.load() << " resync " << l1.resync_bytes.load());
  CHECK(l1.frames.load() == good);  // no good frame lost, no false one accepted
  CHECK(l1.crc_errors.load() + l1.format_errors.load() >= corrupted);
  CHECK(l1.resync_bytes.load() > 0);
  CHECK(l2.frames.load() == 401);
  CHECK(l2.crc_errors.load() == 0);
  const std::vector<Received> rx = h.received();
  INFO(timeline(h, rx) << h.daemon().stats_line() << "\npair rejected "
                       << h.daemon().voter().pair_rejected.load());
  REQUIRE(!rx.empty());
  CHECK(rx.size() >= 390);
  CHECK(rx.back().d.imu[0].frames == good);
  CHECK(rx.back().d.imu[0].crc_errors == l1.crc_errors.load());
}

}  // namespace

TEST_CASE("daemon e2e: garbage and corrupted MAVLink frames are counted, no good frame lost",
          "[daemon_e2e]") {
  garbage_run(ImuProtocol::kMavlink);
}

TEST_CASE("daemon e2e: garbage and corrupted native frames are counted, no good frame lost",
          "[daemon_e2e]") {
  garbage_run(ImuProtocol::kNative);
}

TEST_CASE("daemon e2e: triplex-ukf matches ftimu-replay and isolates a fault on IMU 3",
          "[daemon_e2e]") {
  sim::Scenario s = scenario(4.0, 5);
  s.faults.push_back(sim::parse_fault("imu=3,sensor=accel,axis=y,type=bias,t=2,value=0.4"));
  fault_case(VoteMode::kTriplexUkf, ImuProtocol::kNative, s, [](const Datagram& d) {
    return d.faulty_mask == 0x4 && d.accel_state == Datagram::AutomatonState::fault_on_imu_3 &&
           d.source != Datagram::Source::imu3 && !d.imu[2].healthy;
  });
}

TEST_CASE("daemon e2e: boards at 200 Hz and 250 Hz pair, no link flaps, a gyro bias is isolated",
          "[daemon_e2e]") {
  // The case: before, the 200 Hz board was absent from one set in five, its link
  // automaton flapped every few samples and a 1.74 rad/s gyro bias was never isolated.
  sim::Scenario s = scenario(4.0, 5);
  s.rate = 1000.0;  // the flight's steps; the boards sample on their own clocks
  s.clock.rate = Vec3(200.0, 250.0, 0.0);
  s.clock.phase = Vec3(0.0, 0.001, 0.0);
  s.faults.push_back(sim::parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=2,value=1.74"));
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kNative, s);
  h.config().daemon.sample_rate = 250.0;  // the fastest board's
  h.run(1.0);
  const std::vector<Received> rx = h.received();
  INFO(timeline(h, rx) << h.daemon().stats_line());
  REQUIRE(rx.size() > 900);  // about one per set: 250 Hz and the 200 Hz frames between
  sim::Flight timing(h.scenario());
  int link_not_normal = 0, early_faulty = 0, declared = 0;
  for (const Received& r : rx) {
    const std::int64_t k = h.step_of(r.d);
    if (k < 0) continue;
    const double t = ns_to_seconds(timing.time_ns(k));
    // Until the flight's end: after it both links go silent and time out, as they should.
    if (t < 3.9) link_not_normal += r.d.link_state != Datagram::AutomatonState::normal;
    if (t < 2.0 && r.d.faulty_mask != 0) ++early_faulty;
    if (t > 3.0)
      declared += r.d.faulty_mask == 0x2 &&
                  r.d.gyro_state == Datagram::AutomatonState::fault_on_imu_2 &&
                  r.d.source == Datagram::Source::imu1;
  }
  CHECK(link_not_normal == 0);
  CHECK(early_faulty == 0);
  CHECK(declared > 200);                     // the last second: every datagram says so
  CHECK(rx.back().d.imu[0].frames == 801);   // 200 Hz, t = 0 .. 4 s
  CHECK(rx.back().d.imu[1].frames == 1000);  // 250 Hz from 1 ms
}

TEST_CASE("daemon e2e: an IMU streaming at another rate than daemon.sample_rate is named",
          "[daemon_e2e]") {
  // A 200 Hz flight played at 2x: the boards stream at 400 Hz under the default
  // daemon.sample_rate (200 Hz), the integrator's mistake that pairs badly.
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(14.0));
  h.run(2.0);
  const std::string log = h.log_text();
  INFO(log);
  // The rate is measured from arrival times, so a loaded machine reads a little less
  // than 400 Hz (398 in a CI run): the warning must name a rate near 400, not exactly.
  for (const char* imu : {"imu 1 streams at ", "imu 2 streams at "}) {
    const std::size_t at = log.find(imu);
    REQUIRE(at != std::string::npos);
    const double hz = std::strtod(log.c_str() + at + std::strlen(imu), nullptr);
    INFO(imu << hz << " Hz");
    CHECK(hz > 300.0);
    CHECK(hz < 500.0);
  }
  CHECK(log.find("daemon.sample_rate is 200 Hz: set it to the fastest IMU's rate") !=
        std::string::npos);
}

TEST_CASE("daemon e2e: a stall with the link open is not taken for a wrong stream rate",
          "[daemon_e2e]") {
  // Both boards silent for 2 s in the first 5 s rate window, their ptys open: the
  // window holds 3 s of frames at the right rate, read before as "120 Hz".
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(6.0));
  h.run(1.0, [](io::EmuStep& step) {
    if (step.k >= 300 && step.k < 700) step.len = {};
  });
  const std::string log = h.log_text();
  INFO(log);
  REQUIRE(log.find("imu 1 (" + h.config().daemon.devices[0].path + ") silent") !=
          std::string::npos);
  CHECK(log.find("streams at") == std::string::npos);
}

TEST_CASE("daemon e2e: frames that arrive two in one read are all paired, at their own times",
          "[daemon_e2e]") {
  // IMU 1's frames reach the daemon in pairs (a USB adapter that batches, a reader
  // woken late): the board's own time stamps tell the two apart. Before, both took
  // the read's time, and the pairer refused every second one as too old.
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(2.0));
  // The held frame reaches the daemon a period after it was sampled, by construction.
  // With the shipped wait (2 periods) that leaves one period for scheduling, and a
  // sanitizer build on a loaded 2-core CI machine has descheduled the reader longer
  // (12 of 400 refused in one run). Eight periods leave seven: the property under test
  // is which stamp a batched frame takes, not how fast a slow machine schedules.
  h.config().pairing.max_wait_periods = 8.0;
  std::vector<std::uint8_t> held;
  const io::EmulatorStats st = h.run(1.0, [&](io::EmuStep& step) {
    auto& b = step.bytes[0];
    std::size_t& n = step.len[0];
    if (step.k % 2 == 0) {  // hold this one back
      held.assign(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
      n = 0;
    } else {  // and write it with the next
      std::memmove(b.data() + held.size(), b.data(), n);
      std::copy(held.begin(), held.end(), b.begin());
      n += held.size();
      held.clear();
    }
  });
  REQUIRE(st.steps == 401);
  const std::vector<Received> rx = h.received();
  INFO(h.daemon().stats_line());
  CHECK(h.daemon().link(0).frames.load() == 400);  // the last one stays held
  // Before, every second frame was refused (~200); its stamp is now its sampling time.
  CHECK(h.daemon().voter().pair_rejected.load() <= 10);
  CHECK(h.daemon().link(0).stamps_clamped.load() == 0);
  // One datagram per set of two: the batched frame paired with IMU 2's of its own
  // period, not with the next one's (which left both alone: ~600 datagrams).
  CHECK(rx.size() >= 395);
  CHECK(rx.size() <= 405);
}

TEST_CASE("daemon e2e: a board clock that goes back is logged, and the output goes on",
          "[daemon_e2e]") {
  // IMU 1's board restarts its clock 1 s into the run: from then on its time stamps
  // (HIGHRES_IMU time_usec, the first 8 payload bytes) read 0.9 s less. The stamps
  // absorb it (they only increase); before, nothing said it had happened.
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(2.0));
  const io::EmulatorStats st = h.run(1.0, [&](io::EmuStep& step) {
    std::size_t& n = step.len[0];
    if (n == 0 || step.k < 200) return;
    MavlinkParser parser;
    std::optional<MavlinkFrame> frame;
    parser.feed(std::span<const std::uint8_t>(step.bytes[0].data(), n),
                [&](const MavlinkFrame& f) { frame = f; });
    REQUIRE(frame);
    std::uint64_t t_us = 0;
    std::memcpy(&t_us, frame->payload.data(), sizeof t_us);
    t_us -= 900'000;
    std::memcpy(frame->payload.data(), &t_us, sizeof t_us);
    const MavlinkHeader hdr{frame->seq, frame->sysid, frame->compid, frame->version};
    std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
    n = mavlink_encode_frame(hdr, frame->msgid,
                             std::span<const std::uint8_t>(frame->payload.data(), frame->len), buf);
    std::copy(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n), step.bytes[0].begin());
  });
  REQUIRE(st.steps == 401);
  const std::string log = h.log_text();
  INFO(log);
  CHECK(log.find("imu 1 (" + h.config().daemon.devices[0].path + ") board clock jumped") !=
        std::string::npos);
  CHECK(h.daemon().link(0).clock_jumps.load() == 1);
  CHECK(h.daemon().link(1).clock_jumps.load() == 0);
  CHECK(h.received().size() >= 395);
}

TEST_CASE("daemon e2e: the datagrams before the first voted sample are as PROTOCOL.md says",
          "[daemon_e2e]") {
  // Both boards silent for the first 0.5 s: the idle datagrams (one per
  // daemon.idle_output_period) say "no valid output" with the initial values.
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, scenario(2.0));
  h.run(1.0, [](io::EmuStep& step) {
    if (step.k < 100) step.len = {};
  });
  const std::vector<Received> rx = h.received();
  REQUIRE(!rx.empty());
  std::size_t before = 0;
  std::size_t silent = 0;  // datagrams sent before either board delivered a frame
  std::array<bool, 2> heard{};
  for (const Received& r : rx) {
    if (r.d.sample_time_ns != 0) break;
    ++before;
    const Datagram& d = r.d;
    INFO("datagram " << before);
    CHECK(d.status == Datagram::SystemStatus::no_valid_output);
    CHECK(d.source == Datagram::Source::none);
    CHECK(d.q == std::array<double, 4>{1, 0, 0, 0});
    CHECK(d.euler == std::array<double, 3>{});
    CHECK(d.rates == std::array<double, 3>{});
    CHECK(d.specific_force == std::array<double, 3>{});
    CHECK(d.faulty_mask == 0);
    CHECK(d.reset_counter == 0);
    CHECK(d.delta_q_reset == std::array<double, 4>{1, 0, 0, 0});
    // An IMU's age is -1 until its first good frame; a loaded machine can send
    // an idle datagram after the first frames were read and before the first
    // set is voted, and from then on the age is that of a real frame.
    for (std::size_t i = 0; i < 2; ++i) {
      const std::int64_t age = d.imu[i].last_sample_age_ns;
      if (heard[i]) {
        CHECK(age >= 0);
      } else if (age != -1) {
        CHECK(age >= 0);
        CHECK(age < 1'000'000'000);
        heard[i] = true;
      }
    }
    if (!heard[0] && !heard[1]) ++silent;
  }
  CHECK(silent >= 3);         // 0.5 s at 0.1 s, less the start-up
  CHECK(before < rx.size());  // and then voted samples
}
