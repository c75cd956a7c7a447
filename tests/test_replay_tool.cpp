// The ftimu-replay executable: how its command line and its output paths behave
// (exit status, the one line on stderr, what is left on disk).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "synthetic_imu.hpp"
#include "temp_dir.hpp"

using ftimu::test::slurp;
using ftimu::test::TempDir;

namespace {

const std::string kConfig = std::string(FTIMU_SOURCE_DIR) + "/config/ftimu.yaml";

struct Run {
  int status;
  std::string err;
};

// ftimu-replay with `args` after --config; stdout and stderr go to a directory of
// their own, so the test's directory holds only what the tool left there.
Run replay(std::vector<std::string> args) {
  TempDir logs;
  args.insert(args.begin(), {"--config", kConfig});
  const std::string out = logs.file("stdout");
  const int status =
      ftimu::test::wait_exit(ftimu::test::spawn(ftimu::test::tool_path("ftimu-replay"), args, out));
  return {status, slurp(out + ".err")};
}

}  // namespace

TEST_CASE("ftimu-replay refuses --out and --events naming one file, before writing",
          "[replay_tool]") {
  TempDir dir;
  const std::string imu = dir.write("imu1.csv", ftimu::test::static_imu_log(50));
  const Run r =
      replay({"--imu", imu, "--out", dir.file("run.csv"), "--events", dir.file("sub/../run.csv")});
  CHECK(r.status == 64);
  CHECK_THAT(r.err, Catch::Contains("--out '" + dir.file("run.csv") + "'") &&
                        Catch::Contains("--events") && Catch::Contains("same file"));
  CHECK(dir.entries() == 1);  // only the input: nothing written
}

TEST_CASE("ftimu-replay refuses --out naming an --imu input and leaves the input as it was",
          "[replay_tool]") {
  TempDir dir;
  const std::string text = ftimu::test::static_imu_log(50);
  const std::string imu = dir.write("imu1.csv", text);
  std::filesystem::create_symlink(imu, dir.file("link.csv"));
  for (const std::string& out : {imu, dir.file("link.csv")}) {
    const Run r = replay({"--imu", imu, "--out", out});
    CHECK(r.status == 64);
    CHECK_THAT(r.err, Catch::Contains("--out '" + out + "' and --imu '" + imu + "'"));
    CHECK(slurp(imu) == text);
  }
}

TEST_CASE("ftimu-replay names the path and the real cause when --out is a directory",
          "[replay_tool]") {
  TempDir dir;
  const std::string imu = dir.write("imu1.csv", ftimu::test::static_imu_log(50));
  std::filesystem::create_directory(dir.file("out"));
  const Run r = replay({"--imu", imu, "--out", dir.file("out")});
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains(dir.file("out") + ": ") && Catch::Contains("Is a directory"));
  CHECK_THAT(r.err, !Catch::Contains("disk full"));
  CHECK(dir.entries() == 2);  // the input and the directory, no temporary file
}

TEST_CASE("ftimu-replay removes its temporary files when SIGTERM or SIGINT ends it",
          "[replay_tool]") {
  for (const int sig : {SIGTERM, SIGINT}) {
    TempDir dir, logs;
    // The log is a FIFO the test writes: the replay waits mid-log, its outputs open,
    // for as long as the test wants (no race with a replay that finishes first).
    const std::string imu = dir.file("imu1.csv");
    REQUIRE(::mkfifo(imu.c_str(), 0600) == 0);
    const pid_t pid =
        ftimu::test::spawn(ftimu::test::tool_path("ftimu-replay"),
                           {"--config", kConfig, "--imu", imu, "--out", dir.file("out.csv"),
                            "--events", dir.file("events.jsonl")},
                           logs.file("stdout"));
    const int fd = ::open(imu.c_str(), O_WRONLY);  // waits for the replay to open it
    REQUIRE(fd >= 0);
    // More than zlib's input buffer, which it fills before it parses the header.
    const std::string rows = ftimu::test::static_imu_log(2000);
    REQUIRE(::write(fd, rows.data(), rows.size()) == static_cast<ssize_t>(rows.size()));
    auto temporaries = [&] {
      int n = 0;
      for (const auto& e : std::filesystem::directory_iterator(dir.file("")))
        n += e.path().filename().string().find(".tmp.") != std::string::npos;
      return n;
    };
    for (int i = 0; i < 1000 && temporaries() < 2; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    REQUIRE(temporaries() == 2);
    REQUIRE(::kill(pid, sig) == 0);
    CHECK(ftimu::test::wait_exit(pid) == 128 + sig);
    ::close(fd);
    CHECK(temporaries() == 0);
    CHECK(dir.entries() == 1);  // the FIFO: no output either
  }
}
