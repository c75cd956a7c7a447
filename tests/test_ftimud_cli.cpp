// The ftimud executable: --check-config, and a --simulate run that publishes
// to a loopback subscriber and stops cleanly within a second on SIGTERM/SIGINT.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <vector>

#include "ftimu/client.hpp"
#include "temp_dir.hpp"

extern char** environ;

using namespace std::chrono_literals;

namespace {

const std::string kFtimud = std::string(FTIMU_BINARY_DIR) + "/ftimud";

pid_t spawn(const std::vector<std::string>& args, const std::string& err_file) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(kFtimud.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (err_file + ".err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int e = posix_spawn(&pid, kFtimud.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(e == 0);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST_CASE("ftimud: --check-config accepts the shipped file and refuses bad ones with 78",
          "[ftimud]") {
  ftimu::test::TempDir dir;
  const std::string out = dir.file("out");
  CHECK(wait_exit(spawn(
            {"--config", std::string(FTIMU_SOURCE_DIR) + "/config/ftimud.yaml", "--check-config"},
            out)) == 0);
  const std::string bad = dir.write("bad.yaml", "daemon:\n  mode: quadruplex\n");
  CHECK(wait_exit(spawn({"--config", bad, "--check-config"}, out)) == 78);
  CHECK(ftimu::test::slurp(out + ".err").find("daemon.mode") != std::string::npos);
  const std::string none = dir.write("none.yaml", "daemon:\n  mode: duplex\n");
  CHECK(wait_exit(spawn({"--config", none, "--check-config"}, out)) == 78);
  CHECK(wait_exit(spawn({"--config", none, "--simulate", "--check-config"}, out)) == 0);
  CHECK(wait_exit(spawn({"--config", none, "--bogus"}, out)) == 64);
}

TEST_CASE("ftimud: --simulate publishes, and SIGTERM and SIGINT stop it within 1 s", "[ftimud]") {
  for (const int sig : {SIGTERM, SIGINT}) {
    boost::asio::io_context io;
    ftimu::client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
    ftimu::test::TempDir dir;
    const std::string cfg =
        dir.write("sim.yaml", "daemon:\n  mode: duplex\n  outputs:\n    - port: " +
                                  std::to_string(sub.local_port()) + "\n");
    const pid_t pid = spawn({"--config", cfg, "--simulate", "--fault",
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
