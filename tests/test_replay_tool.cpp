// The ftimu-replay executable: how its command line and its output paths behave
// (exit status, the one line on stderr, what is left on disk), and the summary it
// ends with on stderr unless --quiet.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "flight_logs.hpp"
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
  std::string out;  // stdout
};

// ftimu-replay with `args` after --config; stdout and stderr go to a directory of
// their own, so the test's directory holds only what the tool left there.
Run replay(std::vector<std::string> args) {
  TempDir logs;
  args.insert(args.begin(), {"--config", kConfig});
  const std::string out = logs.file("stdout");
  const int status =
      ftimu::test::wait_exit(ftimu::test::spawn(ftimu::test::tool_path("ftimu-replay"), args, out));
  return {status, slurp(out + ".err"), slurp(out)};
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

namespace {

std::size_t data_rows(const std::string& path) {
  const std::string text = slurp(path);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1;  // header
}

}  // namespace

TEST_CASE("ftimu-replay ends with a summary on stderr: samples, rows, duration, isolations",
          "[replay_tool]") {
  TempDir dir;
  const std::vector<std::string> imus = ftimu::test::write_flight(
      dir, 2, {ftimu::sim::parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=4,value=1.0")});
  const std::string out = dir.file("voted.csv");
  const Run r = replay({"--imu", imus[0], "--imu", imus[1], "--out", out});
  REQUIRE(r.status == 0);
  CHECK(r.out.empty());  // stdout stays free for the user
  INFO(r.err);
  // One paragraph: a single line.
  REQUIRE(!r.err.empty());
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.back() == '\n');
  const std::size_t in = data_rows(imus[0]) + data_rows(imus[1]);
  CHECK_THAT(r.err, Catch::StartsWith("ftimu-replay: duplex, " + std::to_string(in) +
                                      " samples in from 2 logs, " + std::to_string(data_rows(out)) +
                                      " rows out to " + out));
  // The hover of write_flight: 8 s at 200 Hz, t = 0 to 8 s.
  CHECK_THAT(r.err, Catch::Contains("; 8.000 s of flight (t 0.000 to 8.000 s)."));
  CHECK(std::regex_search(r.err,
                          std::regex(R"( [0-9]+ isolations?: gyro on IMU 2 at 4\.[0-9]{3} s)")));
  CHECK(std::regex_search(
      r.err,
      std::regex(
          R"(Degraded [1-9][0-9]?\.[0-9] % of the time, no valid output [0-9.]+ %.*\.\n$)")));

  // Without a fault: nothing isolated.
  TempDir clean;
  const std::vector<std::string> healthy = ftimu::test::write_flight(clean, 2, {}, 3.0);
  const Run c = replay({"--imu", healthy[0], "--imu", healthy[1], "--out", clean.file("v.csv")});
  REQUIRE(c.status == 0);
  // Nothing isolated: degraded only while the filters, levelled on their first sample,
  // wait for a still window to show their tilt (tilt_check.hpp), and the summary says so.
  std::smatch m;
  REQUIRE(std::regex_search(
      c.err, m,
      std::regex(
          R"( No fault isolated\. Degraded ([0-9.]+) % of the time, no valid output 0\.0 %, aligning ([0-9.]+) %)")));
  CHECK(m[1].str() == m[2].str());
  CHECK(std::stod(m[2].str()) < 40.0);  // 1 s of the 3 s: two still windows

  // One IMU: the filter's own output, nothing to isolate.
  const std::string one = dir.write("static.csv", ftimu::test::static_imu_log(400));
  const Run s = replay({"--imu", one, "--out", dir.file("single.csv")});
  REQUIRE(s.status == 0);
  CHECK_THAT(s.err, Catch::StartsWith("ftimu-replay: single, 400 samples in from 1 log, ") &&
                        Catch::Contains("; 1.995 s of flight (t 0.000 to 1.995 s).") &&
                        Catch::Contains("Single IMU: no automata, nothing to isolate."));
}

TEST_CASE("ftimu-replay --quiet: nothing on stderr, the same outputs byte for byte",
          "[replay_tool]") {
  TempDir dir;
  const std::vector<std::string> imus = ftimu::test::write_flight(
      dir, 2, {ftimu::sim::parse_fault("imu=1,sensor=accel,axis=y,type=bias,t=3,value=0.3")}, 5.0);
  auto args = [&](const std::string& tag) {
    return std::vector<std::string>{"--imu",    imus[0],
                                    "--imu",    imus[1],
                                    "--out",    dir.file(tag + ".csv"),
                                    "--events", dir.file(tag + ".jsonl")};
  };
  const Run talking = replay(args("talking"));
  std::vector<std::string> quiet_args = args("quiet");
  quiet_args.push_back("--quiet");
  const Run quiet = replay(quiet_args);
  REQUIRE(talking.status == 0);
  REQUIRE(quiet.status == 0);
  CHECK_THAT(talking.err, Catch::Contains("accel on IMU 1 at 3."));
  CHECK(quiet.err.empty());
  CHECK(quiet.out.empty());
  const std::string csv = slurp(dir.file("talking.csv"));
  CHECK(csv.size() > 1000);
  CHECK(csv == slurp(dir.file("quiet.csv")));
  CHECK(slurp(dir.file("talking.jsonl")) == slurp(dir.file("quiet.jsonl")));
}

TEST_CASE("ftimu-replay --events marks the transitions the preflight check made",
          "[replay_tool][preflight]") {
  // Two boards standing still, IMU 2's gyro reading 0.6 rad/s: beyond any part's turn-on
  // bias (fdir.preflight.gyro 0.4), isolated once the automata start, and said so.
  TempDir dir;
  ftimu::test::StaticImu bad;
  bad.gyro_bias = ftimu::Vec3(0.6, 0.0, 0.0);
  bad.rng.seed(8);
  const std::string imu1 = dir.write("imu1.csv", ftimu::test::static_imu_log(1200));
  const std::string imu2 = dir.write("imu2.csv", ftimu::test::static_imu_log(bad, 1200));
  const Run r = replay({"--mode", "duplex", "--imu", imu1, "--imu", imu2, "--out",
                        dir.file("out.csv"), "--events", dir.file("events.jsonl")});
  REQUIRE(r.status == 0);
  const std::string events = slurp(dir.file("events.jsonl"));
  CHECK_THAT(events, Catch::Contains("\"sensor\": \"gyro\", \"from\": \"alert\", \"to\": "
                                     "\"fault\", \"imu\": 2, \"isolated\": [2], \"cause\": "
                                     "\"preflight\"}"));
  CHECK_THAT(r.err, Catch::Contains("gyro on IMU 2"));
}

TEST_CASE("ftimu-replay --flights replays every flight, names a bad one and exits 1",
          "[replay_tool]") {
  TempDir data, out;
  for (const char* flight : {"a", "b"}) {
    TempDir logs;
    std::filesystem::create_directory(data.file(flight));
    for (const std::string& log : ftimu::test::write_flight(logs, 2, {}, 4.0))
      std::filesystem::copy_file(
          log, std::filesystem::path(data.file(flight)) / std::filesystem::path(log).filename());
  }
  const Run good =
      replay({"--flights", data.file(""), "--out-dir", out.file("run"), "--jobs", "2"});
  CHECK(good.status == 0);
  CHECK_THAT(good.err, Catch::Contains("] a: duplex, ") && Catch::Contains("] b: duplex, ") &&
                           Catch::Contains("2 flights, 2 replayed, 0 failed"));
  CHECK(std::filesystem::exists(out.file("run/a/attitude.csv")));
  CHECK(std::filesystem::exists(out.file("run/b/events.jsonl")));
  CHECK(std::filesystem::exists(out.file("run/summary.csv")));

  data.write("b/imu1.csv", "t,ax,ay,az,gx,gy,gz,mx,my,mz\n0.0,0,0,-9.8,0,0,0,nan,nan,nan\nx\n");
  const Run bad = replay({"--flights", data.file(""), "--out-dir", out.file("run2"), "--quiet"});
  CHECK(bad.status == 1);
  CHECK_THAT(bad.err, Catch::Contains("] b: " + data.file("b/imu1.csv") + ":3: ") &&
                          Catch::Contains("2 flights, 1 replayed, 1 failed"));
  CHECK_THAT(bad.err, !Catch::Contains("] a: "));  // --quiet: only what went wrong

  const Run mixed = replay({"--flights", data.file(""), "--out-dir", out.file("run3"), "--imu",
                            data.file("a/imu1.csv")});
  CHECK(mixed.status == 64);
  CHECK_THAT(mixed.err, Catch::Contains("--flights and --out-dir replace --imu"));
  CHECK(replay({"--flights", data.file("")}).status == 64);
  CHECK(replay({"--flights", data.file(""), "--out-dir", out.file("r4"), "--imus", "1,1"}).status ==
        64);
}
