// The ftimud executable: --check-config, and a --simulate run that publishes
// to a loopback subscriber and stops cleanly within a second on SIGTERM/SIGINT.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <thread>
#include <vector>

#include "ftimu/client.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

using namespace std::chrono_literals;
using ftimu::test::spawn;
using ftimu::test::wait_exit;

namespace {
const std::string kFtimud = ftimu::test::tool_path("ftimud");
}  // namespace

TEST_CASE("ftimud: --check-config accepts the shipped file and refuses bad ones with 78",
          "[ftimud]") {
  ftimu::test::TempDir dir;
  const std::string out = dir.file("out");
  CHECK(wait_exit(spawn(
            kFtimud,
            {"--config", std::string(FTIMU_SOURCE_DIR) + "/config/ftimud.yaml", "--check-config"},
            out)) == 0);
  const std::string bad = dir.write("bad.yaml", "daemon:\n  mode: quadruplex\n");
  CHECK(wait_exit(spawn(kFtimud, {"--config", bad, "--check-config"}, out)) == 78);
  CHECK(ftimu::test::slurp(out + ".err").find("daemon.mode") != std::string::npos);
  const std::string none = dir.write("none.yaml", "daemon:\n  mode: duplex\n");
  CHECK(wait_exit(spawn(kFtimud, {"--config", none, "--check-config"}, out)) == 78);
  CHECK(wait_exit(spawn(kFtimud, {"--config", none, "--simulate", "--check-config"}, out)) == 0);
  CHECK(wait_exit(spawn(kFtimud, {"--config", none, "--bogus"}, out)) == 64);
}

TEST_CASE("ftimud: --simulate publishes, and SIGTERM and SIGINT stop it within 1 s", "[ftimud]") {
  for (const int sig : {SIGTERM, SIGINT}) {
    boost::asio::io_context io;
    ftimu::client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
    ftimu::test::TempDir dir;
    const std::string cfg =
        dir.write("sim.yaml", "daemon:\n  mode: duplex\n  outputs:\n    - port: " +
                                  std::to_string(sub.local_port()) + "\n");
    const pid_t pid = spawn(kFtimud,
                            {"--config", cfg, "--simulate", "--fault",
                             "imu=2,sensor=gyro,axis=x,type=bias,t=1,value=0.5"},
                            dir.file("out"));
    int received = 0;
    bool ok_seen = false;
    const auto until = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < until) {
      if (auto r = sub.receive(100ms)) {
        ++received;
        ok_seen |= r->datagram.status != ftimu::Datagram::SystemStatus::no_valid_output;
      }
    }
    CHECK(received > 300);  // 200 Hz for most of 3 s
    CHECK(ok_seen);
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(::kill(pid, sig) == 0);
    const int code = wait_exit(pid);
    const auto took = std::chrono::steady_clock::now() - t0;
    CHECK(code == 0);
    CHECK(took < 1s);
    const std::string log = ftimu::test::slurp(dir.file("out"));
    INFO(log);
    CHECK(log.find("stopping") != std::string::npos);
    CHECK(log.find("ftimud stopped") != std::string::npos);
  }
}

TEST_CASE("ftimud: every class of configuration error names its place, exits 78, starts nothing",
          "[ftimud]") {
  ftimu::test::TempDir dir;
  const std::string out = dir.file("out");
  struct Case {
    const char* what;
    std::string text;
    std::vector<std::string> expected;  // every line must be in stderr
  };
  const std::vector<Case> cases = {
      {"syntax", "daemon: [\n", {"e.yaml:2:1: end of sequence flow not found"}},
      {"unknown key", "daemon:\n  bogus: 1\n", {"e.yaml:2:3: daemon.bogus: unknown key"}},
      {"duplicate key",
       "daemon:\n  mode: duplex\n  mode: single\n",
       {"e.yaml:3:3: daemon.mode: duplicate key (first at line 2:3)"}},
      {"wrong type",
       "daemon:\n  sample_rate: fast\n",
       {"e.yaml:2:16: daemon.sample_rate: expected number, got string \"fast\""}},
      {"out of range, all at once",
       "daemon:\n  sample_rate: 0\n  threads:\n    voter:\n      priority: 120\n"
       "      cpus: [1, 1]\n",
       {"e.yaml:2:16: daemon.sample_rate: must be in [1, 10000] Hz, got 0",
        "e.yaml:5:17: daemon.threads.voter.priority: must be in [0, 99]",
        "e.yaml:6:13: daemon.threads.voter.cpus: CPU 1 listed twice"}},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const std::string file = dir.write("e.yaml", c.text);
    for (const bool check : {true, false}) {
      std::vector<std::string> args = {"--config", file, "--simulate"};
      if (check) args.push_back("--check-config");
      CHECK(wait_exit(spawn(kFtimud, args, out)) == 78);
      const std::string err = ftimu::test::slurp(out + ".err");
      INFO(err);
      for (const std::string& e : c.expected) CHECK(err.find(e) != std::string::npos);
      CHECK(ftimu::test::slurp(out).find("running") == std::string::npos);
    }
  }
  CHECK(wait_exit(spawn(kFtimud, {"--config", dir.file("missing.yaml")}, out)) == 78);
  CHECK(ftimu::test::slurp(out + ".err").find("missing.yaml: cannot open") != std::string::npos);
}
