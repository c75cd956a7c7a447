// ftimu-sub: shows the daemon's output to a person — the voted attitude, the
// health of each IMU and the automata's transitions — as a terminal display
// refreshed 10 times a second, or prints one CSV row per datagram (--csv).
#include <unistd.h>
#include <csignal>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>

#include "ftimu/client.hpp"
#include "ftimu/core/fdir/monitor_state.hpp"
#include "ftimu/io/common/cli.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-sub [--port N] [--bind ADDR] [--group MCAST] [--csv] [--duration S]\n"
    "  --port N       UDP port (default 14660; 0: any free port, printed at start)\n"
    "  --bind ADDR    local address to bind (default 0.0.0.0)\n"
    "  --group MCAST  join this IPv4 multicast group\n"
    "  --csv          one CSV row per datagram on stdout instead of the display\n"
    "                 (without --csv and not on a terminal: one summary line per second)\n"
    "  --duration S   exit after S seconds (default: until Ctrl-C)\n"
    "On stderr: the address and port it listens on, at start, and a warning when no\n"
    "datagram has come for 2 s (once per silence; the datagram format: docs/PROTOCOL.md).\n";

// A silence this long gets one warning on stderr: a running ftimud sends at the IMU
// rate, and every daemon.idle_output_period (0.1 s by default) when every IMU is
// silent, so 2 s without a datagram means none reaches this socket.
constexpr auto kSilenceWarning = std::chrono::seconds(2);

volatile sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

constexpr double kDeg = 57.29577951308232;

// The state names of the core's one table (monitor_state.hpp), a fault with the IMU
// its wire code names: "fault (imu 2)", as the daemon's log writes it.
const char* state_name(ftimu::Datagram::AutomatonState s) {
  static const auto kNames = [] {
    std::array<std::string, ftimu::kUndecidableCode + 1> names;
    for (std::size_t c = 0; c < names.size(); ++c) {
      const auto d = ftimu::decode_state_code(static_cast<std::uint8_t>(c));
      names[c] = ftimu::to_string(d->state);
      if (d->imu >= 0) names[c] += " (imu " + std::to_string(d->imu + 1) + ")";
    }
    return names;
  }();
  const auto c = static_cast<std::size_t>(s);
  return c < kNames.size() ? kNames[c].c_str() : "?";
}
const char* status_name(ftimu::Datagram::SystemStatus s) {
  static const char* kNames[] = {"OK", "DEGRADED", "NO VALID OUTPUT"};
  return kNames[static_cast<int>(s)];
}
const char* source_name(ftimu::Datagram::Source s) {
  static const char* kNames[] = {"none", "imu 1", "imu 2", "imu 3", "blend"};
  return kNames[static_cast<int>(s)];
}

void print_csv_header() {
  std::printf(
      "sequence,sample_time,publish_time,status,source,faulty,qw,qx,qy,qz,roll,pitch,yaw,p,q,r,"
      "fx,fy,fz,accel_state,gyro_state,mag_state,link_state,reset_counter");
  for (int i = 1; i <= 3; ++i)
    std::printf(",imu%d_present,imu%d_healthy,imu%d_frames,imu%d_crc_errors,imu%d_age", i, i, i, i,
                i);
  // Version 2's condition (empty fields for a version 1 datagram).
  std::printf(",version,heading_unaided,heading_unaided_since,no_output_since");
  for (int i = 1; i <= 3; ++i) std::printf(",imu%d_accel_source,imu%d_mag_source", i, i);
  std::printf(",aligning,aligning_since,mag_disturbed\n");
}

// A sensor source as the CSV and the display write it: own, imu N, none.
std::string source_text(std::uint8_t s) {
  if (s == ftimu::DatagramCondition::kOwn) return "own";
  if (s == ftimu::DatagramCondition::kNone) return "none";
  return "imu " + std::to_string(s);
}

void print_csv(const ftimu::Datagram& d) {
  std::printf(
      "%u,%.6f,%.6f,%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%"
      "d,%d,%d,%u",
      d.sequence, d.sample_time_ns * 1e-9, d.publish_time_ns * 1e-9, static_cast<int>(d.status),
      static_cast<int>(d.source), d.faulty_mask, d.q[0], d.q[1], d.q[2], d.q[3], d.euler[0],
      d.euler[1], d.euler[2], d.rates[0], d.rates[1], d.rates[2], d.specific_force[0],
      d.specific_force[1], d.specific_force[2], static_cast<int>(d.accel_state),
      static_cast<int>(d.gyro_state), static_cast<int>(d.mag_state), static_cast<int>(d.link_state),
      d.reset_counter);
  for (const auto& h : d.imu)
    std::printf(",%d,%d,%u,%u,%.6f", h.present, h.healthy, h.frames, h.crc_errors,
                h.last_sample_age_ns < 0 ? -1.0 : h.last_sample_age_ns * 1e-9);
  std::printf(",%u", d.version);
  if (d.version < 2) {
    std::printf(",,,,,,,,,,,,\n");
    return;
  }
  const ftimu::DatagramCondition& c = d.condition;
  auto since = [](std::int64_t ns) { return ns < 0 ? -1.0 : ns * 1e-9; };
  std::printf(",%d,%.6f,%.6f", c.heading_unaided ? 1 : 0, since(c.heading_unaided_since_ns),
              since(c.no_output_since_ns));
  for (std::size_t i = 0; i < 3; ++i)
    std::printf(",%s,%s", source_text(c.accel_source[i]).c_str(),
                source_text(c.mag_source[i]).c_str());
  std::printf(",%d,%.6f,%d\n", c.aligning ? 1 : 0, since(c.aligning_since_ns),
              c.mag_disturbed ? 1 : 0);
}

// What changed between two datagrams, as event lines for the display.
void diff_events(const ftimu::Datagram& a, const ftimu::Datagram& b, double t,
                 std::deque<std::string>& events) {
  char buf[160];
  auto add = [&](const char* what, const char* from, const char* to) {
    std::snprintf(buf, sizeof buf, "%9.3f  %-12s %s -> %s", t, what, from, to);
    events.emplace_back(buf);
    if (events.size() > 8) events.pop_front();
  };
  if (a.status != b.status) add("status", status_name(a.status), status_name(b.status));
  if (a.source != b.source) add("source", source_name(a.source), source_name(b.source));
  if (a.accel_state != b.accel_state)
    add("accel", state_name(a.accel_state), state_name(b.accel_state));
  if (a.gyro_state != b.gyro_state) add("gyro", state_name(a.gyro_state), state_name(b.gyro_state));
  if (a.mag_state != b.mag_state) add("mag", state_name(a.mag_state), state_name(b.mag_state));
  if (a.link_state != b.link_state) add("link", state_name(a.link_state), state_name(b.link_state));
  for (int i = 0; i < 3; ++i) {
    const auto& x = a.imu[static_cast<std::size_t>(i)];
    const auto& y = b.imu[static_cast<std::size_t>(i)];
    char what[16];
    std::snprintf(what, sizeof what, "imu %d", i + 1);
    if (x.present != y.present)
      add(what, x.present ? "present" : "absent", y.present ? "present" : "absent");
    else if (x.healthy != y.healthy)
      add(what, x.healthy ? "healthy" : "unhealthy", y.healthy ? "healthy" : "unhealthy");
  }
  if (b.version < 2 || a.version < 2) return;
  const ftimu::DatagramCondition &p = a.condition, &c = b.condition;
  if (p.heading_unaided != c.heading_unaided)
    add("heading", p.heading_unaided ? "gyros" : "aided", c.heading_unaided ? "gyros" : "aided");
  if (p.aligning != c.aligning)
    add("tilt", p.aligning ? "aligning" : "aligned", c.aligning ? "aligning" : "aligned");
  if (p.mag_disturbed != c.mag_disturbed)
    add("field", p.mag_disturbed ? "disturbed" : "clean", c.mag_disturbed ? "disturbed" : "clean");
  for (std::size_t i = 0; i < 3; ++i) {
    char what[24];
    std::snprintf(what, sizeof what, "imu %zu accel", i + 1);
    if (p.accel_source[i] != c.accel_source[i])
      add(what, source_text(p.accel_source[i]).c_str(), source_text(c.accel_source[i]).c_str());
    std::snprintf(what, sizeof what, "imu %zu mag", i + 1);
    if (p.mag_source[i] != c.mag_source[i])
      add(what, source_text(p.mag_source[i]).c_str(), source_text(c.mag_source[i]).c_str());
  }
}

void draw(const ftimu::Datagram& d, double rate, const ftimu::client::SubscriberStats& st,
          const std::deque<std::string>& events, bool have) {
  std::string s = "\x1b[H\x1b[2J";  // home, clear
  char buf[256];
  s += "ftimu-sub: voted attitude from ftimud\n\n";
  if (!have) {
    s += "waiting for datagrams...\n";
    std::fputs(s.c_str(), stdout);
    std::fflush(stdout);
    return;
  }
  std::snprintf(buf, sizeof buf,
                "status  %-16s source %-6s faulty imus 0x%x   %.0f datagrams/s  lost %llu\n\n",
                status_name(d.status), source_name(d.source), d.faulty_mask, rate,
                static_cast<unsigned long long>(st.lost));
  s += buf;
  std::snprintf(buf, sizeof buf, "roll  %8.2f deg   pitch %8.2f deg   yaw %8.2f deg\n",
                d.euler[0] * kDeg, d.euler[1] * kDeg, d.euler[2] * kDeg);
  s += buf;
  std::snprintf(buf, sizeof buf, "p     %8.2f deg/s q     %8.2f deg/s r   %8.2f deg/s\n",
                d.rates[0] * kDeg, d.rates[1] * kDeg, d.rates[2] * kDeg);
  s += buf;
  std::snprintf(buf, sizeof buf, "q     [%.4f %.4f %.4f %.4f]   resets %u\n\n", d.q[0], d.q[1],
                d.q[2], d.q[3], d.reset_counter);
  s += buf;
  std::snprintf(buf, sizeof buf, "automata  accel %-13s gyro %-13s mag %-13s link %-13s\n\n",
                state_name(d.accel_state), state_name(d.gyro_state), state_name(d.mag_state),
                state_name(d.link_state));
  s += buf;
  const bool v2 = d.version >= 2;
  if (v2 && d.condition.heading_unaided) {
    std::snprintf(buf, sizeof buf, "heading   ON THE GYROS (%s) since %.3f s\n\n",
                  d.condition.mag_disturbed ? "every magnetometer's field disturbed"
                                            : "no healthy magnetometer",
                  d.condition.heading_unaided_since_ns * 1e-9);
    s += buf;
  }
  if (v2 && d.condition.aligning) {
    std::snprintf(buf, sizeof buf,
                  "tilt      ALIGNING (started in flight, not shown right yet) since %.3f s\n\n",
                  d.condition.aligning_since_ns * 1e-9);
    s += buf;
  }
  s += "imu  present healthy   frames  crc err  resync B  seq gaps  age ms";
  s += v2 ? "  accel from  mag from\n" : "\n";
  for (int i = 0; i < d.imu_count && i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const auto& h = d.imu[k];
    std::snprintf(buf, sizeof buf, "%3d  %-7s %-7s %8u %8u %9u %9u %7.1f", i + 1,
                  h.present ? "yes" : "NO", h.healthy ? "yes" : "NO", h.frames, h.crc_errors,
                  h.resync_bytes, h.sequence_gaps,
                  h.last_sample_age_ns < 0 ? -1.0 : h.last_sample_age_ns * 1e-6);
    s += buf;
    if (v2) {
      std::snprintf(buf, sizeof buf, "  %-10s  %s",
                    source_text(d.condition.accel_source[k]).c_str(),
                    source_text(d.condition.mag_source[k]).c_str());
      s += buf;
    }
    s += "\n";
  }
  s += "\nevents (t = sample time, s)\n";
  for (const auto& e : events) s += "  " + e + "\n";
  std::fputs(s.c_str(), stdout);
  std::fflush(stdout);
}

int run(ftimu::cli::Args& args) {
  ftimu::client::SubscriberOptions opt;
  bool csv = false;
  double duration = -1.0;
  while (args.next()) {
    if (args.is("--port"))
      opt.port = static_cast<std::uint16_t>(args.integer(0, 65535));
    else if (args.is("--bind"))
      opt.bind_address = args.value();
    else if (args.is("--group"))
      opt.multicast_group = args.value();
    else if (args.is("--csv"))
      csv = true;
    else if (args.is("--duration"))
      duration = args.number(1e-3, 1e9);
    else
      args.unknown();
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  boost::asio::io_context io;
  ftimu::client::Subscriber sub(io, opt);
  std::string where = opt.bind_address + ":" + std::to_string(sub.local_port());
  if (!opt.multicast_group.empty()) where += " (multicast group " + opt.multicast_group + ")";
  std::fprintf(stderr, "ftimu-sub: listening for ftimud datagrams on UDP %s\n", where.c_str());
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_heard = start;  // the start, or the last valid datagram
  bool warned = false;
  auto last_draw = start - std::chrono::seconds(1);
  ftimu::Datagram last{};
  bool have = false;
  std::deque<std::string> events;
  std::uint64_t window_count = 0;
  auto window_start = start;
  double rate = 0.0;
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  // Times on screen count from the first voted sample heard (the daemon's start, when
  // both start together, as in tools/demo), not from the host's boot: CLOCK_MONOTONIC
  // stamps read as the machine's uptime. The CSV keeps the raw stamps.
  std::int64_t t0_ns = 0;
  auto since_first = [&](const ftimu::Datagram& d) {
    if (t0_ns == 0 && d.sample_time_ns != 0) t0_ns = d.sample_time_ns;
    return t0_ns == 0 || d.sample_time_ns == 0 ? 0.0 : (d.sample_time_ns - t0_ns) * 1e-9;
  };
  if (csv) print_csv_header();
  if (!csv && !tty)
    std::printf(
        "columns: t = s since the first voted sample heard; status OK | DEGRADED | NO VALID "
        "OUTPUT; src = what the attitude comes from (imu 1..3, blend of the healthy, none); "
        "faulty = isolated IMUs as bits (0x1 IMU 1, 0x2 IMU 2, 0x4 IMU 3); roll, pitch, "
        "yaw in degrees; then the state of each fault automaton (docs/PROTOCOL.md)\n");
  while (!g_stop) {
    const auto now = clock::now();
    if (duration > 0 && now - start >= std::chrono::duration<double>(duration)) break;
    if (auto r = sub.receive(std::chrono::milliseconds(50))) {
      if (csv) {
        print_csv(r->datagram);
      } else if (have) {
        diff_events(last, r->datagram, since_first(r->datagram), events);
      }
      last = r->datagram;
      since_first(last);
      have = true;
      ++window_count;
      last_heard = clock::now();
      warned = false;
    } else if (!warned && clock::now() - last_heard >= kSilenceWarning) {
      std::fprintf(stderr,
                   "ftimu-sub: no datagram for %lld s on UDP %s: is ftimud running, with an "
                   "output (daemon.outputs) to this address and port?\n",
                   static_cast<long long>(kSilenceWarning.count()), where.c_str());
      warned = true;
    }
    if (!csv && !tty && have && clock::now() - last_draw >= std::chrono::seconds(1)) {
      // Not a terminal (a pipe, a log): one plain line per second, no escape codes.
      std::printf(
          "t %8.3f  %-15s src %-5s faulty 0x%x  roll %7.2f  pitch %7.2f  yaw %7.2f deg  accel %s "
          "gyro %s mag %s link %s\n",
          since_first(last), status_name(last.status), source_name(last.source), last.faulty_mask,
          last.euler[0] * kDeg, last.euler[1] * kDeg, last.euler[2] * kDeg,
          state_name(last.accel_state), state_name(last.gyro_state), state_name(last.mag_state),
          state_name(last.link_state));
      std::fflush(stdout);
      last_draw = clock::now();
    }
    if (!csv && tty && clock::now() - last_draw >= std::chrono::milliseconds(100)) {
      const double w = std::chrono::duration<double>(clock::now() - window_start).count();
      if (w >= 1.0) {
        rate = static_cast<double>(window_count) / w;
        window_count = 0;
        window_start = clock::now();
      }
      draw(last, rate, sub.stats(), events, have);
      last_draw = clock::now();
    }
  }
  if (csv)
    std::fflush(stdout);
  else
    std::printf("\nreceived %llu datagrams (lost %llu, invalid %llu)\n",
                static_cast<unsigned long long>(sub.stats().accepted),
                static_cast<unsigned long long>(sub.stats().lost),
                static_cast<unsigned long long>(sub.stats().bad_crc + sub.stats().bad_magic +
                                                sub.stats().bad_size + sub.stats().bad_field));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-sub", kUsage, argc, argv, run);
}
