// ftimud as a service: SIGHUP reloads the thresholds in flight (a good file
// changes them, a bad one keeps the running set), and the systemd
// notifications (READY=1, RELOADING=1, STATUS=, STOPPING=1) reach
// $NOTIFY_SOCKET. Observed from outside, as systemd and the controller see it.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "daemon_harness.hpp"  // RealtimeScope
#include "ftimu/client.hpp"
#include "ftimu/io/sim/pty.hpp"
#include "notify_socket.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

using namespace std::chrono_literals;

namespace {

// Gyro thresholds far above any fault, the preflight check's too (the simulated vehicle
// stands for 5 s, and the fault at 2.5 s is beyond any part's turn-on bias): the
// automaton never alerts.
const char* kBlindGyro =
    "fdir:\n  gyro:\n    alert_threshold: 50\n    clear_threshold: 25\n  preflight:\n    gyro: "
    "0\n";
// A 0.5 rad/s gyro bias on IMU 2 at 2.5 s: the defaults isolate it within 0.2 s.
const char* kFault = "imu=2,sensor=gyro,axis=x,type=bias,t=2.5,value=0.5";

struct Flight {
  bool isolated_imu2 = false;  // a datagram said IMU 2 is faulty
  int datagrams = 0;
  int exit_code = -1;
  std::string log;
};

// Runs ftimud --simulate with `initial` as its file for 4.5 s; at 1 s the file
// is replaced by `reloaded` and SIGHUP sent.
Flight fly(const std::string& initial, const std::string& reloaded,
           const ftimu::test::NotifySocket* sd = nullptr) {
  boost::asio::io_context io;
  ftimu::client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
  ftimu::test::TempDir dir;
  const std::string head =
      "daemon:\n  mode: duplex\n  outputs:\n    - port: " + std::to_string(sub.local_port()) + "\n";
  const std::string cfg = dir.write("ftimud.yaml", head + initial);
  std::vector<std::string> env;
  if (sd != nullptr) env = {"NOTIFY_SOCKET=" + sd->path()};
  const pid_t pid =
      ftimu::test::spawn(ftimu::test::tool_path("ftimud"),
                         {"--config", cfg, "--simulate", "--fault", kFault}, dir.file("out"), env);
  Flight f;
  const auto start = std::chrono::steady_clock::now();
  bool reloaded_yet = false;
  while (std::chrono::steady_clock::now() - start < 4500ms) {
    if (!reloaded_yet && std::chrono::steady_clock::now() - start > 1s) {
      dir.write("ftimud.yaml", head + reloaded);
      REQUIRE(::kill(pid, SIGHUP) == 0);
      reloaded_yet = true;
    }
    if (auto r = sub.receive(50ms)) {
      ++f.datagrams;
      f.isolated_imu2 |= (r->datagram.faulty_mask & 0x2) != 0;
    }
  }
  REQUIRE(::kill(pid, SIGTERM) == 0);
  f.exit_code = ftimu::test::wait_exit(pid);
  f.log = ftimu::test::slurp(dir.file("out"));
  return f;
}

}  // namespace

TEST_CASE("ftimud: SIGHUP with a good file changes the thresholds in flight", "[ftimud]") {
  // Blind at start; the reload restores the defaults before the fault at 2.5 s.
  const Flight f = fly(kBlindGyro, "");
  INFO(f.log);
  CHECK(f.exit_code == 0);
  CHECK(f.datagrams > 600);  // 200 Hz, never interrupted by the reload
  CHECK(f.isolated_imu2);
  CHECK(f.log.find("reload 1: applied fdir.gyro") != std::string::npos);

  // Control: without the reload the blind thresholds miss the same fault.
  const Flight blind = fly(kBlindGyro, kBlindGyro);
  INFO(blind.log);
  CHECK_FALSE(blind.isolated_imu2);
  CHECK(blind.log.find("reload 1: no live setting changed") != std::string::npos);
}

TEST_CASE("ftimud: SIGHUP with a bad file keeps the running thresholds and says why", "[ftimud]") {
  // The bad file would blind the gyro automaton, but one bad key refuses all of it.
  const Flight f = fly("",
                       "fdir:\n  gyro:\n    alert_threshold: 50\n    clear_threshold: 25\n"
                       "    alert_windw: 0.1\n");
  INFO(f.log);
  CHECK(f.exit_code == 0);
  CHECK(f.datagrams > 600);
  CHECK(f.isolated_imu2);
  CHECK(f.log.find("reload refused, running configuration kept: ") != std::string::npos);
  CHECK(f.log.find("ftimud.yaml:9:5: fdir.gyro.alert_windw: unknown key (did you mean "
                   "'alert_window'?)") != std::string::npos);
  CHECK(f.log.find("applied") == std::string::npos);
}

TEST_CASE("ftimud: systemd hears READY=1, STATUS=, RELOADING=1 around a reload and STOPPING=1",
          "[ftimud]") {
  ftimu::test::TempDir dir;
  ftimu::test::NotifySocket sd(dir.file("notify"));
  const Flight f = fly("", "  sample_rate: 100\n", &sd);
  INFO(f.log);
  CHECK(f.exit_code == 0);
  std::this_thread::sleep_for(50ms);  // the last datagram to the socket
  std::vector<std::string> order;
  for (const auto& n : sd.received())
    if (n.text.rfind("STATUS=", 0) != 0) order.push_back(n.text.substr(0, n.text.find('\n')));
  const std::vector<std::string> expected = {"READY=1", "RELOADING=1", "READY=1", "STOPPING=1"};
  CHECK(order == expected);
  const auto reloading = sd.received();
  bool monotonic = false, status_normal = false;
  for (const auto& n : reloading) {
    monotonic |= n.text.find("RELOADING=1\nMONOTONIC_USEC=") == 0;
    status_normal |= n.text.find("STATUS=normal; imu 1: ") == 0;
  }
  CHECK(monotonic);
  CHECK(status_normal);
  // The sample rate cannot change live: the reload says so instead of pretending.
  CHECK(f.log.find("daemon.sample_rate changed but cannot change while running") !=
        std::string::npos);
}

TEST_CASE("ftimud: under journald every log line starts with its syslog priority", "[ftimud]") {
  ftimu::test::TempDir dir;
  const std::string out = dir.write("journal", "");
  struct stat st {};
  REQUIRE(::stat(out.c_str(), &st) == 0);
  // systemd sets JOURNAL_STREAM to the device:inode of the stream it connects.
  const std::string journal =
      "JOURNAL_STREAM=" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const std::string cfg =
      dir.write("d.yaml", "daemon:\n  mode: duplex\n  outputs:\n    - port: 9\n");
  const pid_t pid = ftimu::test::spawn(ftimu::test::tool_path("ftimud"),
                                       {"--config", cfg, "--simulate"}, out, {journal});
  std::this_thread::sleep_for(1s);
  REQUIRE(::kill(pid, SIGTERM) == 0);
  CHECK(ftimu::test::wait_exit(pid) == 0);
  const std::string log = ftimu::test::slurp(out);
  INFO(log);
  std::size_t lines = 0;
  for (std::size_t at = 0; at < log.size(); at = log.find('\n', at) + 1) {
    ++lines;
    const std::string line = log.substr(at, log.find('\n', at) - at);
    CHECK(line.size() > 3);
    CHECK(line[0] == '<');
    CHECK((line[1] >= '2' && line[1] <= '7'));
    CHECK(line[2] == '>');
  }
  CHECK(lines >= 3);
  CHECK(log.find("<6>ftimud running: 2 IMU(s)") != std::string::npos);  // no time stamp either
}

namespace {

// ftimud --simulate publishing to `sub` for `seconds`, while `during` runs on
// this thread; the longest silence between datagrams after the first, in ms.
struct Watched {
  int datagrams = 0;
  double longest_gap_ms = 0.0;
  int exit_code = -1;
};

template <class F>
Watched watch(const std::vector<std::string>& extra_env, const std::string& out,
              const std::string& err, F&& during) {
  boost::asio::io_context io;
  ftimu::client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
  ftimu::test::TempDir dir;
  const std::string cfg = dir.write("d.yaml", "daemon:\n  mode: duplex\n  outputs:\n    - port: " +
                                                  std::to_string(sub.local_port()) + "\n");
  const pid_t pid = ftimu::test::spawn(ftimu::test::tool_path("ftimud"),
                                       {"--config", cfg, "--simulate"}, out, extra_env, err);
  Watched w;
  std::atomic<bool> done{false};
  std::thread rx([&] {
    const ftimu::test::RealtimeScope rt(9);  // the controller's receiver, as the daemon's
    auto last = std::chrono::steady_clock::time_point{};
    while (!done) {
      if (auto r = sub.receive(20ms)) {
        const auto now = std::chrono::steady_clock::now();
        if (w.datagrams++ > 0)
          w.longest_gap_ms = std::max(
              w.longest_gap_ms, std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
      }
    }
  });
  std::this_thread::sleep_for(1s);  // running and streaming
  during(pid);
  std::this_thread::sleep_for(500ms);
  done = true;
  rx.join();
  REQUIRE(::kill(pid, SIGTERM) == 0);
  w.exit_code = ftimu::test::wait_exit(pid);
  return w;
}

}  // namespace

TEST_CASE("ftimud: a storm of 100 SIGHUPs in a second neither stalls the output nor stops it",
          "[ftimud]") {
  ftimu::test::TempDir dir;
  const Watched w = watch({}, dir.file("out"), dir.file("err"), [](pid_t pid) {
    for (int i = 0; i < 100; ++i) {
      REQUIRE(::kill(pid, SIGHUP) == 0);
      std::this_thread::sleep_for(10ms);
    }
  });
  const std::string log = ftimu::test::slurp(dir.file("out"));
  INFO(log);
  CHECK(w.exit_code == 0);
  CHECK(w.datagrams > 400);         // 2.5 s at 200 Hz, less the start
  CHECK(w.longest_gap_ms < 100.0);  // a stall is far longer; this is scheduling
  // Signals that arrive during a reload coalesce; every reload that ran succeeded.
  CHECK(log.find("reload 1: no live setting changed") != std::string::npos);
  CHECK(log.find("reload refused") == std::string::npos);
  CHECK(log.find("has not applied it") == std::string::npos);
}

TEST_CASE("ftimud: a log that cannot be written (disk full) does not stop the output", "[ftimud]") {
  // /dev/full: every write fails with ENOSPC, as on a full disk.
  const Watched w = watch({}, "/dev/full", "/dev/full", [](pid_t pid) {
    REQUIRE(::kill(pid, SIGHUP) == 0);  // more log lines to fail on
    std::this_thread::sleep_for(1s);
  });
  CHECK(w.exit_code == 0);
  CHECK(w.datagrams > 400);
  CHECK(w.longest_gap_ms < 100.0);  // a stall is far longer; this is scheduling
}

TEST_CASE("ftimud: SIGHUP with an empty or partial file is refused as --check-config refuses it",
          "[ftimud]") {
  // Without --simulate the devices are required: a file that lost them (emptied by a
  // failed copy, or only the thresholds written) must not reset every live setting to
  // its built-in default, which "applied" once did.
  ftimu::io::PtyPair imu1, imu2;
  ftimu::test::TempDir dir;
  const std::string full = "daemon:\n  mode: duplex\n  devices:\n    - path: " + imu1.path() +
                           "\n    - path: " + imu2.path() +
                           "\nfdir:\n  gyro:\n    alert_window: 0.2\n";
  const std::string cfg = dir.write("ftimud.yaml", full);
  const pid_t pid =
      ftimu::test::spawn(ftimu::test::tool_path("ftimud"), {"--config", cfg}, dir.file("out"));
  std::this_thread::sleep_for(500ms);
  for (const std::string& text :
       {std::string(), std::string("fdir:\n  gyro:\n    alert_window: 0.3\n")}) {
    dir.write("ftimud.yaml", text);
    REQUIRE(::kill(pid, SIGHUP) == 0);
    std::this_thread::sleep_for(300ms);
  }
  REQUIRE(::kill(pid, SIGTERM) == 0);
  CHECK(ftimu::test::wait_exit(pid) == 0);
  const std::string log = ftimu::test::slurp(dir.file("out"));
  INFO(log);
  std::size_t refused = 0;
  for (std::size_t at = log.find("reload refused, running configuration kept: " + cfg +
                                 ":1:1: daemon.devices: no IMU devices configured");
       at != std::string::npos;
       at = log.find("reload refused, running configuration kept: " + cfg + ":1:1: daemon.devices",
                     at + 1))
    ++refused;
  CHECK(refused == 2);
  CHECK(log.find("applied") == std::string::npos);
  // --check-config says the same of the file the daemon refused last.
  const pid_t check = ftimu::test::spawn(ftimu::test::tool_path("ftimud"),
                                         {"--config", cfg, "--check-config"}, dir.file("check"));
  CHECK(ftimu::test::wait_exit(check) == 78);
  CHECK(ftimu::test::slurp(dir.file("check") + ".err")
            .find("daemon.devices: no IMU devices configured") != std::string::npos);
}
