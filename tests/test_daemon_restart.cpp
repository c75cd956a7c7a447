// ftimud killed in flight (SIGKILL, as a crash or a watchdog abort leaves it) and started
// again, as systemd's Restart=on-failure does after RestartSec= (200 ms in
// ftimud.service), the simulated IMUs streaming on throughout (issue 19, items 3-4).
// With the warm state the first attitude published after the restart is the filters'
// as they stopped, as old as the gap; without it the filters level themselves in the
// air and the datagram says `aligning` while their tilt is not shown.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "daemon_harness.hpp"  // RealtimeScope, Received
#include "ftimu/client.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/sim/imu_emulator.hpp"
#include "ftimu/sim/flight.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

using namespace ftimu;
using namespace std::chrono_literals;
using ftimu::test::Received;

namespace {

struct Restarted {
  std::vector<Received> rx;            // every datagram, with its receive time
  std::vector<std::int64_t> write_ns;  // when each flight step was written
  std::vector<Quat> truth;             // each step's true attitude
  std::int64_t restarted_ns = 0;       // when the second daemon was spawned
  std::string log;                     // the second daemon's output
};

// 12 s of the paper profile (on the ground until 5 s); the daemon killed at 8 s and
// spawned again 0.2 s later, with its state file kept or removed.
Restarted fly(bool keep_state) {
  test::TempDir dir;
  sim::Scenario scenario;
  scenario.seed = 19;
  scenario.imus = 2;
  scenario.duration = 12.0;
  boost::asio::io_context io;
  client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
  std::vector<std::unique_ptr<io::EmuLink>> links;
  std::vector<io::ImuFrameEncoderOptions> encoders;
  std::ostringstream yaml;
  yaml << "daemon:\n  mode: duplex\n  reopen_backoff_min: 0.02\n  reopen_backoff_max: 0.05\n"
       << "  stats_period: 0\n  outputs:\n    - port: " << sub.local_port()
       << "\n      version: 2\n"
       << "  state:\n    path: " << dir.file("state") << "\n  devices:\n";
  for (int i = 0; i < 2; ++i) {
    links.push_back(io::EmuLink::pty(dir.file("imu" + std::to_string(i + 1))));
    yaml << "    - path: " << links.back()->path() << "\n      protocol: mavlink\n";
    io::ImuFrameEncoderOptions o;
    o.protocol = ImuProtocol::kMavlink;
    o.compid = static_cast<std::uint8_t>(1 + i);
    o.imu_id = static_cast<std::uint8_t>(i);
    encoders.push_back(o);
  }
  const std::string cfg = dir.write("ftimud.yaml", yaml.str());
  const std::string exe = test::tool_path("ftimud");
  Restarted r;
  {
    sim::Flight truth(scenario);
    sim::FlightStep step;
    while (truth.next(step)) r.truth.push_back(step.truth.q);
  }
  std::atomic<pid_t> pid{test::spawn(exe, {"--config", cfg}, dir.file("out1"))};
  std::this_thread::sleep_for(300ms);  // the ptys opened (frames before are flushed)

  std::mutex m;
  std::atomic<bool> stop_rx{false};
  std::thread rx([&] {
    const test::RealtimeScope rt(9);
    while (!stop_rx.load())
      if (auto d = sub.receive(20ms)) {
        std::lock_guard<std::mutex> g(m);
        r.rx.push_back({d->datagram, io::monotonic_ns()});
      }
  });
  std::atomic<bool> stop_killer{false};
  const auto start = std::chrono::steady_clock::now();
  std::thread killer([&] {
    while (!stop_killer.load() && std::chrono::steady_clock::now() - start < 8s)
      std::this_thread::sleep_for(5ms);
    if (stop_killer.load()) return;
    ::kill(pid.load(), SIGKILL);
    int status = 0;
    ::waitpid(pid.load(), &status, 0);
    std::this_thread::sleep_for(200ms);  // RestartSec=200ms
    if (!keep_state) std::filesystem::remove(dir.file("state"));
    r.restarted_ns = io::monotonic_ns();
    pid = test::spawn(exe, {"--config", cfg}, dir.file("out2"));
  });
  auto source = io::make_flight_source(scenario, false);
  std::vector<io::EmuLink*> raw;
  for (auto& l : links) raw.push_back(l.get());
  io::ImuEmulator emu(*source, raw, encoders, 1.0);
  std::atomic<bool> stop{false};
  {
    const test::RealtimeScope rt(11);
    emu.run(stop, -1, {}, [&](const io::EmuStep&, std::int64_t w) { r.write_ns.push_back(w); });
  }
  stop_killer = true;
  killer.join();
  std::this_thread::sleep_for(150ms);
  stop_rx = true;
  rx.join();
  ::kill(pid.load(), SIGTERM);
  test::wait_exit(pid.load());
  for (const char* name : {"out2", "out2.err"}) {
    std::ifstream in(dir.file(name));
    r.log += std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return r;
}

// The tilt of datagram `d` against the truth of the step its sample came from.
double tilt_error(const Restarted& r, const Datagram& d) {
  auto it = std::upper_bound(r.write_ns.begin(), r.write_ns.end(), d.sample_time_ns);
  if (it == r.write_ns.begin()) return -1.0;
  const std::size_t k = static_cast<std::size_t>(it - r.write_ns.begin()) - 1;
  if (k >= r.truth.size()) return -1.0;
  const Quat q(d.q[0], d.q[1], d.q[2], d.q[3]);
  return tilt_between(q, r.truth[k]);
}

}  // namespace

TEST_CASE("ftimud: killed in flight and restarted, it goes on from its warm state",
          "[ftimud][warm state]") {
  const Restarted r = fly(true);
  INFO(r.log);
  REQUIRE(r.restarted_ns > 0);
  const Received* first = nullptr;
  double worst = 0.0;
  int after = 0;
  bool aligning = false;
  for (const Received& x : r.rx) {
    if (x.recv_ns < r.restarted_ns || x.d.status == Datagram::SystemStatus::no_valid_output)
      continue;
    if (first == nullptr) first = &x;
    ++after;
    worst = std::max(worst, tilt_error(r, x.d));
    aligning = aligning || x.d.condition.aligning;
  }
  REQUIRE(first != nullptr);
  const double e = tilt_error(r, first->d);
  INFO("first datagram after the restart: " << e << " rad from the truth, "
                                            << (first->recv_ns - r.restarted_ns) / 1'000'000
                                            << " ms after the spawn; worst after " << worst);
  CHECK(r.log.find("attitude filter resumed from the warm state") != std::string::npos);
  CHECK(e >= 0.0);
#ifdef FTIMU_SANITIZED
  // A sanitized ftimud starts several times slower: the attitude it restores is as old as
  // that longer gap. Still far from a levelling's (0.1 rad here, the next case).
  CHECK(e <= 0.05);
#else
  CHECK(e <= 0.02);
#endif
  CHECK(worst < 0.05);
  CHECK_FALSE(aligning);
  CHECK(after > 500);
}

TEST_CASE("ftimud: killed in flight and restarted without its state, it is aligning until shown",
          "[ftimud][warm state]") {
  const Restarted r = fly(false);
  INFO(r.log);
  REQUIRE(r.restarted_ns > 0);
  int aligning = 0, ok_above = 0, after = 0;
  double worst_aligning = 0.0;
  for (const Received& x : r.rx) {
    if (x.recv_ns < r.restarted_ns || x.d.status == Datagram::SystemStatus::no_valid_output)
      continue;
    ++after;
    const double e = tilt_error(r, x.d);
    if (x.d.condition.aligning) {
      ++aligning;
      worst_aligning = std::max(worst_aligning, e);
      CHECK(x.d.status != Datagram::SystemStatus::ok);
    } else if (e > 0.05) {
      ++ok_above;
    }
  }
  INFO(aligning << " of " << after << " datagrams aligning, up to " << worst_aligning
                << " rad off");
  CHECK(r.log.find("resumed") == std::string::npos);
  CHECK(after > 500);
  CHECK(aligning > 0);
  CHECK(ok_above == 0);  // never presented as aligned while 0.05 rad off
}
