// Hardware faults a flight computer sees, through the daemon's real threads:
// IMUs unplugged and replugged again and again, and both lost at once. The
// published stream must never stall while an IMU is healthy, every event must
// be counted and visible in the datagram and the log, and with no IMU left the
// controller must be told so, not fed stale attitude. And one corrupted sample with a
// good CRC (issue 23) never reaches the controller.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

#include "daemon_harness.hpp"

using namespace ftimu;
using ftimu::test::DaemonHarness;
using ftimu::test::Received;

namespace {

sim::Scenario flight(double seconds) {
  sim::Scenario s;
  s.duration = seconds;
  s.seed = 5;
  return s;
}

// The longest silence between two datagrams received in [from_ns, to_ns], in ms.
double longest_gap_ms(const std::vector<Received>& rx, std::int64_t from_ns, std::int64_t to_ns) {
  double worst = 0.0;
  for (std::size_t i = 1; i < rx.size(); ++i)
    if (rx[i - 1].recv_ns >= from_ns && rx[i].recv_ns <= to_ns)
      worst = std::max(worst, static_cast<double>(rx[i].recv_ns - rx[i - 1].recv_ns) * 1e-6);
  return worst;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("daemon e2e: each IMU unplugged and replugged ten times, output never stalls",
          "[daemon_e2e]") {
  // Every 2 s from t = 1 s: IMU 1 out for 0.5 s, then IMU 2 out for 0.5 s.
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, flight(23.0));
  std::int64_t first_unplug_ns = 0;
  h.run(1.0, [&](io::EmuStep& step) {
    if (step.k < 200 || step.k >= 200 + 10 * 400) return;
    const std::int64_t phase = (step.k - 200) % 400;
    if (phase == 0 && first_unplug_ns == 0) first_unplug_ns = io::monotonic_ns();
    if (phase == 0) h.link(0).unplug();
    if (phase == 100) h.link(0).replug();
    if (phase == 200) h.link(1).unplug();
    if (phase == 300) h.link(1).replug();
  });
  const std::vector<Received> rx = h.received();
  const std::string log = h.log_text();
  INFO(h.daemon().stats_line() << "\n" << log);
  for (int i = 0; i < 2; ++i) {
    CHECK(h.daemon().link(i).losses.load() == 10);
    CHECK(h.daemon().link(i).opens.load() == 11);
    const std::string& path = h.config().daemon.devices[static_cast<std::size_t>(i)].path;
    CHECK(count_of(log, "imu " + std::to_string(i + 1) + " (" + path + ") link lost") == 10);
  }
  // One IMU was always plugged in: full-rate output throughout, never "no valid
  // output" (until the flight ends: then both go silent).
  const std::int64_t end_ns = h.write_ns().back();
  // A stall would last the link timeout or the idle period (100 ms); normal
  // pauses are the pairer's max_wait (10 ms) plus the emulator's own, which
  // under the sanitizers on 2 cores reached 41 ms.
  CHECK(longest_gap_ms(rx, first_unplug_ns, end_ns) < 75.0);
  std::size_t no_output = 0, one_absent = 0;
  const Received* last = nullptr;
  for (const Received& r : rx) {
    if (r.recv_ns < first_unplug_ns || r.recv_ns > end_ns) continue;
    last = &r;
    no_output += r.d.status == Datagram::SystemStatus::no_valid_output;
    one_absent += !r.d.imu[0].present || !r.d.imu[1].present;
  }
  CHECK(no_output == 0);
  if (no_output != 0) {  // the story, for the failure report
    std::ostringstream story;
    int prev = -1;
    for (const Received& r : rx) {
      const int key = static_cast<int>(r.d.status) * 100 + r.d.faulty_mask * 10 +
                      static_cast<int>(r.d.link_state);
      if (key != prev)
        story << (r.recv_ns - first_unplug_ns) / 1'000'000 << " ms: status " << int(r.d.status)
              << " faulty " << int(r.d.faulty_mask) << " link " << int(r.d.link_state) << " accel "
              << int(r.d.accel_state) << " gyro " << int(r.d.gyro_state) << " mag "
              << int(r.d.mag_state) << " present " << r.d.imu[0].present << r.d.imu[1].present
              << "\n";
      prev = key;
    }
    UNSCOPED_INFO(story.str());
  }
  CHECK(one_absent > 1500);  // 20 × 0.5 s of one IMU away, at 200 Hz, less reopen time
  CHECK(rx.size() > 4000);
  // Both back at the end of the flight, output valid. (Whether the last one
  // replugged is re-admitted yet depends on its restarted filter's tilt
  // converging within readmit_attitude of the other's, which in flight can take
  // longer than the 4.5 s left here.)
  REQUIRE(last != nullptr);
  CHECK(last->d.imu[0].present);
  CHECK(last->d.imu[1].present);
  CHECK(last->d.faulty_mask != 0x3);
  CHECK(last->d.status != Datagram::SystemStatus::no_valid_output);
}

TEST_CASE("daemon e2e: both IMUs lost at once, the controller is told and output resumes",
          "[daemon_e2e]") {
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, flight(6.5));
  std::int64_t lost_ns = 0, back_ns = 0;
  h.run(1.0, [&](io::EmuStep& step) {
    if (step.k == 400) {  // 2 s: both cables out for 1 s
      lost_ns = io::monotonic_ns();
      h.link(0).unplug();
      h.link(1).unplug();
    }
    if (step.k == 600) {
      back_ns = io::monotonic_ns();
      h.link(0).replug();
      h.link(1).replug();
    }
  });
  const std::vector<Received> rx = h.received();
  INFO(h.daemon().stats_line() << "\n" << h.log_text());
  std::size_t idle = 0, idle_flagged = 0;
  for (const Received& r : rx) {
    if (r.recv_ns < lost_ns + 200'000'000 || r.recv_ns > back_ns) continue;
    ++idle;
    // What a controller checks: the status, and that no IMU is there.
    idle_flagged += r.d.status == Datagram::SystemStatus::no_valid_output &&
                    r.d.source == Datagram::Source::none && !r.d.imu[0].present &&
                    !r.d.imu[1].present && r.d.imu[0].last_sample_age_ns > 100'000'000;
  }
  // daemon.idle_output_period 0.1 s: about 8 in the 0.8 s examined.
  CHECK(idle >= 6);
  CHECK(idle <= 10);
  CHECK(idle_flagged == idle);
  CHECK(h.daemon().voter().idle_datagrams.load() >= idle);
  CHECK(longest_gap_ms(rx, 0, h.write_ns().back()) < 150.0);  // the idle datagrams keep coming
  CHECK(h.log_text().find("no voted sample for") != std::string::npos);
  // Replugged: the link automaton's probation (1 s), then normal output again:
  // the last 2 s of the flight.
  std::size_t ok_at_end = 0;
  for (const Received& r : rx)
    ok_at_end += r.recv_ns > back_ns + 1'500'000'000 && r.d.status == Datagram::SystemStatus::ok;
  CHECK(ok_at_end > 350);
}

namespace {

// The largest rotation between consecutive datagrams of steps 300-780 of the flight (the
// start-up learning over, the flight not over), in degrees.
double largest_step_deg(const DaemonHarness& h, const std::vector<Received>& rx) {
  double worst = 0.0;
  for (std::size_t i = 1; i < rx.size(); ++i) {
    const std::int64_t k = h.step_of(rx[i].d);
    if (k < 300 || k > 780) continue;
    const auto& a = rx[i - 1].d.q;
    const auto& b = rx[i].d.q;
    const double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    worst = std::max(worst, 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / 3.141592653589793);
  }
  return worst;
}

// One frame of IMU 2 at t = 2 s carries `sensor` y + `value` (its unit), with a good
// CRC (the magnetometer: for 10 ms, one sample of it at 100 Hz). `refused`: the sample
// is refused whole; else only its magnetometer is dropped.
void one_bad_sample(const char* sensor, double value, const char* reason, bool refused = true) {
  sim::Scenario s = flight(4.0);
  char fault[128];
  std::snprintf(fault, sizeof fault, "imu=2,sensor=%s,axis=y,type=bias,t=2,t_end=%s,value=%g",
                sensor, std::strcmp(sensor, "mag") == 0 ? "2.009" : "2.004", value);
  s.faults.push_back(sim::parse_fault(fault));
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  h.config().daemon.outputs.front().version = 2;  // the aligning flag
  h.run(1.0);
  const std::vector<Received> rx = h.received();
  const std::string log = h.log_text();
  INFO(h.daemon().stats_line() << "\n" << log);
  REQUIRE(rx.size() > 700);
  // The controller never sees it: no step in the attitude (the flight turns < 0.3° per
  // datagram), nobody declared faulty.
  CHECK(largest_step_deg(h, rx) < 1.0);
  // The set without the refused sample is voted from IMU 1 alone: degraded for that
  // datagram (one IMU left, docs/PROTOCOL.md), never "no valid output". A set that
  // misses a frame shows it in the link state (Alert): the refused sample's, and on a
  // loaded machine a late frame's, which the pairer leaves out alike; and until the
  // filters, levelled on the ground, have their tilt shown by a still window (aligning,
  // the first second). Degraded for any other reason would be the refused sample's harm.
  bool faulty = false;
  int degraded_otherwise = 0, no_output = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const Datagram& d = rx[i].d;
    const std::int64_t k = h.step_of(d);
    if (k < 50 || k > 780) continue;
    faulty = faulty || d.faulty_mask != 0;
    degraded_otherwise += d.status == Datagram::SystemStatus::degraded &&
                          d.link_state != Datagram::AutomatonState::alert && !d.condition.aligning;
    no_output += d.status == Datagram::SystemStatus::no_valid_output;
  }
  CHECK_FALSE(faulty);
  CHECK(degraded_otherwise == 0);
  CHECK(no_output == 0);
  // Counted in the health record and named in the log, with the device.
  CHECK(rx.back().d.imu[1].rejected == (refused ? 1 : 0));
  CHECK(h.daemon().link(1).mag_dropped.load() == (refused ? 0u : 1u));
  CHECK(rx.back().d.imu[0].rejected == 0);
  const std::string& path = h.config().daemon.devices[1].path;
  CHECK(log.find("imu 2 (" + path + ") ingress check: " + reason) != std::string::npos);
}

}  // namespace

TEST_CASE("daemon e2e: one absurd gyro sample is refused at ingress, not published",
          "[daemon_e2e]") {
  // Before the ingress checks: pitch +75° for 25 ms with status ok, then a stepped reset.
  one_bad_sample("gyro", 1e30, "sample out of range");
}

TEST_CASE("daemon e2e: one absurd accelerometer sample is refused at ingress, not published",
          "[daemon_e2e]") {
  // Before: IMU 2 isolated by the accelerometer automaton, never re-admitted.
  one_bad_sample("accel", 1e30, "sample out of range");
}

TEST_CASE("daemon e2e: one absurd magnetometer sample drops that magnetometer reading only",
          "[daemon_e2e]") {
  // Before: IMU 2 isolated by the magnetometer automaton, never re-admitted.
  one_bad_sample("mag", 1e30, "magnetometer reading not finite or out of range", false);
}

TEST_CASE("daemon e2e: one in-range gyro spike is refused at ingress, not published",
          "[daemon_e2e]") {
  // Before: 30 rad/s for one frame moved the published pitch by 4°, silently, for good.
  one_bad_sample("gyro", 30.0, "gyro step faster than a vehicle turns");
}

namespace {

// The published attitude of each emulator step (the datagram whose sample is that step's).
std::map<std::int64_t, std::array<double, 4>> attitude_by_step(const DaemonHarness& h,
                                                               const std::vector<Received>& rx) {
  std::map<std::int64_t, std::array<double, 4>> q;
  for (const Received& r : rx)
    if (r.d.status != Datagram::SystemStatus::no_valid_output) q[h.step_of(r.d)] = r.d.q;
  return q;
}

double angle_deg(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / 3.141592653589793;
}

}  // namespace

TEST_CASE("daemon e2e: a gyro spike below the step bound leaves the published attitude",
          "[daemon_e2e]") {
  // One frame of IMU 2 with y gyro + 5 rad/s at t = 2 s: in range, and below the ingress
  // step bound (10 rad/s per sample). Before the spike guard it turned IMU 2's filter by
  // 1.4° and the blended output by 0.7°, which the accelerometer took back over seconds.
  // The same flight without the spike is the reference, step by step.
  DaemonHarness clean(VoteMode::kDuplex, ImuProtocol::kMavlink, flight(4.0));
  clean.run(1.0);
  sim::Scenario s = flight(4.0);
  s.faults.push_back(
      sim::parse_fault("imu=2,sensor=gyro,axis=y,type=bias,t=2,t_end=2.004,value=5"));
  DaemonHarness spiked(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  spiked.run(1.0);
  const auto ref = attitude_by_step(clean, clean.received());
  const std::vector<Received> rx = spiked.received();
  INFO(spiked.daemon().stats_line() << "\n" << spiked.log_text());
  std::vector<double> moved;
  bool faulty = false, gyro_alert = false;
  for (const Received& r : rx) {
    const std::int64_t k = spiked.step_of(r.d);
    if (k < 300 || k > 780) continue;
    faulty = faulty || r.d.faulty_mask != 0;
    gyro_alert = gyro_alert || r.d.gyro_state != Datagram::AutomatonState::normal;
    const auto it = ref.find(k);
    if (k >= 400 && it != ref.end() && r.d.status != Datagram::SystemStatus::no_valid_output)
      moved.push_back(angle_deg(it->second, r.d.q));
  }
  REQUIRE(moved.size() > 300);
  std::sort(moved.begin(), moved.end());
  // A set that one daemon voted from both frames and the other from one (a frame late on a
  // loaded machine) differs by the two filters' difference: the percentile, not the largest.
  CHECK(moved[moved.size() * 95 / 100] < 0.2);
  CHECK(moved[moved.size() / 2] < 0.05);
  CHECK_FALSE(faulty);
  CHECK_FALSE(gyro_alert);  // the monitor saw the reading used in its place
}

TEST_CASE(
    "daemon e2e: an accelerometer fault on IMU 1 and a magnetometer fault on IMU 2 "
    "cost those sensors, not the output",
    "[daemon_e2e]") {
  // Issue 19. Before the reconfiguration: both IMUs out of the output once the second
  // fault was isolated, "no valid output" with a healthy gyro, accelerometer and
  // magnetometer on the airframe.
  sim::Scenario s = flight(13.0);
  s.faults.push_back(sim::parse_fault("imu=1,sensor=accel,axis=x,type=bias,t=5,value=0.2"));
  s.faults.push_back(sim::parse_fault("imu=2,sensor=mag,axis=x,type=bias,t=8,value=0.2"));
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  h.config().daemon.outputs.front().version = 2;  // with the output's condition
  h.run(1.0);
  const std::vector<Received> rx = h.received();
  const std::string log = h.log_text();
  INFO(h.daemon().stats_line() << "\n" << log);
  REQUIRE(rx.size() > 2000);
  int no_output = 0;
  Datagram last;  // the last voted datagram of the flight (then the emulator stops)
  for (const Received& r : rx) {
    const std::int64_t k = h.step_of(r.d);
    if (k < 1000 || k > 2550) continue;
    no_output += r.d.status == Datagram::SystemStatus::no_valid_output;
    last = r.d;
  }
  CHECK(no_output == 0);
  CHECK(last.status == Datagram::SystemStatus::degraded);
  CHECK(last.faulty_mask == 0x3);  // a sensor isolated on each
  CHECK(last.source == Datagram::Source::blend);
  CHECK(last.accel_state == Datagram::AutomatonState::fault_on_imu_1);
  CHECK(last.mag_state == Datagram::AutomatonState::fault_on_imu_2);
  // Version 2 tells the controller what each filter runs on.
  REQUIRE(last.version == 2);
  CHECK(last.condition.accel_source[0] == 2);  // IMU 1's filter: IMU 2's accelerometer
  CHECK(last.condition.mag_source[0] == DatagramCondition::kOwn);
  CHECK(last.condition.accel_source[1] == DatagramCondition::kOwn);
  CHECK(last.condition.mag_source[1] == 1);  // IMU 2's filter: IMU 1's magnetometer
  CHECK_FALSE(last.condition.heading_unaided);
  CHECK(last.condition.heading_unaided_since_ns == -1);
  CHECK(last.condition.no_output_since_ns == -1);
  const std::string& p1 = h.config().daemon.devices[0].path;
  const std::string& p2 = h.config().daemon.devices[1].path;
  CHECK(log.find("imu 1 (" + p1 + ") filter: accelerometer isolated, fed from imu 2's") !=
        std::string::npos);
  CHECK(log.find("imu 2 (" + p2 + ") filter: magnetometer isolated, fed from imu 1's") !=
        std::string::npos);
}

TEST_CASE(
    "daemon e2e: with no healthy magnetometer left the datagram says the heading runs "
    "on the gyros, and since when",
    "[daemon_e2e]") {
  // IMU 2's magnetometer isolated at 4 s, IMU 1 unplugged at 7 s for good: IMU 2's filter
  // goes on with its own gyro and accelerometer, no magnetometer (issue 19).
  sim::Scenario s = flight(11.0);
  s.faults.push_back(sim::parse_fault("imu=2,sensor=mag,axis=x,type=bias,t=4,value=0.2"));
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  h.config().daemon.outputs.front().version = 2;
  h.run(1.0, [&](io::EmuStep& step) {
    if (step.k == 1400) h.link(0).unplug();
  });
  const std::vector<Received> rx = h.received();
  INFO(h.daemon().stats_line() << "\n" << h.log_text());
  int no_output = 0;
  Datagram last, first_unaided;
  bool unaided_seen = false;
  for (const Received& r : rx) {
    const std::int64_t k = h.step_of(r.d);
    if (k < 900 || k > 2150) continue;  // from the magnetometer's isolation to the end
    no_output += r.d.status == Datagram::SystemStatus::no_valid_output;
    if (r.d.condition.heading_unaided && !unaided_seen) first_unaided = r.d, unaided_seen = true;
    last = r.d;
  }
  CHECK(no_output == 0);
  REQUIRE(last.version == 2);
  CHECK(last.status == Datagram::SystemStatus::degraded);
  CHECK(last.source == Datagram::Source::imu2);
  CHECK(last.condition.heading_unaided);
  CHECK(last.condition.mag_source[1] == DatagramCondition::kNone);
  REQUIRE(unaided_seen);
  // Since the first datagram that said so, which came within 0.3 s of the unplug (the
  // link's timeout, then the voter's next set).
  CHECK(last.condition.heading_unaided_since_ns ==
        first_unaided.condition.heading_unaided_since_ns);
  CHECK(first_unaided.condition.heading_unaided_since_ns == first_unaided.sample_time_ns);
  CHECK(h.step_of(first_unaided) >= 1400);
  CHECK(h.step_of(first_unaided) < 1400 + 60);
}
