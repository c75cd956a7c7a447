#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/replay.hpp"
#include "synthetic_imu.hpp"
#include "temp_dir.hpp"

using namespace ftimu;

namespace {

std::string good_log(int rows) {
  return test::static_imu_log(rows);
}

io::ReplayOptions options_for(const test::TempDir& dir, const std::string& imu) {
  io::ReplayOptions o;
  o.imu_paths = {imu};
  o.out_path = dir.file("out.csv");
  o.events_path = dir.file("events.jsonl");
  return o;
}

// Data rows of the replay's output in `dir`.
int output_rows(const test::TempDir& dir) {
  io::CsvReader out(dir.file("out.csv"));
  std::vector<double> row;
  int rows = 0;
  while (out.next(row)) ++rows;
  return rows;
}

// Runs a replay expected to fail; returns the message and checks nothing was left behind.
std::string replay_error(const test::TempDir& dir, const std::string& imu) {
  const std::size_t before = dir.entries();
  try {
    io::run_replay(options_for(dir, imu));
  } catch (const io::InputError& e) {
    CHECK(dir.entries() == before);  // no output, not even a temporary file
    return e.what();
  }
  FAIL("replay accepted bad input");
  return {};
}

}  // namespace

TEST_CASE("replay of a good log writes one row per sample with the contract's columns",
          "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv", good_log(400));
  io::run_replay(options_for(dir, imu));
  io::CsvReader out(dir.file("out.csv"));
  out.require_prefix(
      {"t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r", "faulty"});
  std::vector<double> row;
  int rows = 0;
  while (out.next(row)) ++rows;
  CHECK(rows == 400);
  CHECK(test::slurp(dir.file("events.jsonl")).empty());
}

TEST_CASE("replay is byte-identical run to run and reads gzip", "[replay]") {
  test::TempDir dir;
  const std::string text = good_log(300);
  const std::string plain = dir.write("imu1.csv", text);
  {
    io::CsvWriter gz(dir.file("imu1.csv.gz"), {});
    gz.line(text.substr(0, text.size() - 1));
    gz.commit();
  }
  auto o = options_for(dir, plain);
  io::run_replay(o);
  const std::string first = test::slurp(o.out_path);
  io::run_replay(o);
  CHECK(test::slurp(o.out_path) == first);
  o.imu_paths = {dir.file("imu1.csv.gz")};
  io::run_replay(o);
  CHECK(test::slurp(o.out_path) == first);
}

TEST_CASE("replay names the file when it is missing", "[replay][errors]") {
  test::TempDir dir;
  const std::string msg = replay_error(dir, dir.file("absent.csv"));
  CHECK_THAT(msg, Catch::Contains("absent.csv: cannot open"));
}

TEST_CASE("replay rejects a bad header naming line 1", "[replay][errors]") {
  test::TempDir dir;
  const std::string imu =
      dir.write("imu1.csv", "t,ax,ay,az,gx,gy,gz,mx,my\n0,0,0,-9.8,0,0,0,1,0\n");
  CHECK_THAT(replay_error(dir, imu), Catch::Contains("imu1.csv:1: bad header"));
}

TEST_CASE("replay rejects time that does not increase, naming the line", "[replay][errors]") {
  test::TempDir dir;
  std::string text = good_log(5);
  text += "0.001000,0,0,-9.8,0,0,0,0.2,0,0.4\n";  // line 7: goes back in time
  const std::string imu = dir.write("imu1.csv", text);
  CHECK_THAT(replay_error(dir, imu), Catch::Contains("imu1.csv:7: time does not increase"));
}

TEST_CASE("replay rejects a NaN gyro, naming line and column", "[replay][errors]") {
  test::TempDir dir;
  std::string text = good_log(3);
  text += "0.100000,0,0,-9.8,0,nan,0,0.2,0,0.4\n";  // line 5
  const std::string imu = dir.write("imu1.csv", text);
  CHECK_THAT(replay_error(dir, imu), Catch::Contains("imu1.csv:5: column 'gy' is not finite"));
}

TEST_CASE("replay rejects a truncated line, naming it", "[replay][errors]") {
  test::TempDir dir;
  std::string text = good_log(4);
  text += "0.100000,0,0,-9.8,0,0";  // line 6, cut off mid-row
  const std::string imu = dir.write("imu1.csv", text);
  CHECK_THAT(replay_error(dir, imu), Catch::Contains("imu1.csv:6: truncated line"));
}

TEST_CASE("replay accepts nan magnetometer rows and extra columns", "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv",
                                    "t,ax,ay,az,gx,gy,gz,mx,my,mz,temp\n"
                                    "0.000,0,0,-9.8,0,0,0,0.2,0,0.4,25\n"
                                    "0.005,0,0,-9.8,0,0,0,nan,nan,nan,25\n"
                                    "0.010,0,0,-9.8,0,0,0,0.2,0,0.4,25\n");
  io::run_replay(options_for(dir, imu));
  CHECK(output_rows(dir) == 3);
}

// Regression (fuzz_csv, fuzz/corpus/csv/regression-empty-file-leak): the reader's
// constructor threw on an empty file without closing it, leaking the descriptor
// and zlib's buffers on every rejected file.
TEST_CASE("a CSV file rejected as empty is closed again", "[replay][errors]") {
  test::TempDir dir;
  const std::string empty = dir.write("empty.csv", "");
  auto open_fds = [] {
    return std::distance(std::filesystem::directory_iterator("/proc/self/fd"),
                         std::filesystem::directory_iterator{});
  };
  const auto before = open_fds();
  for (int i = 0; i < 3; ++i) {
    CHECK_THROWS_WITH(io::ImuLogReader(empty), Catch::Contains("empty.csv: empty file"));
  }
  CHECK(open_fds() == before);
}

TEST_CASE("replay through a symlinked --out replaces the file it points to and keeps the link",
          "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv", good_log(50));
  const std::string real = dir.write("real.csv", "old content\n");
  std::filesystem::create_symlink("real.csv", dir.file("out.csv"));  // relative, as ln -s makes
  io::run_replay(options_for(dir, imu));
  CHECK(std::filesystem::is_symlink(dir.file("out.csv")));
  CHECK(test::slurp(real).rfind("t,qw,qx,qy,qz,", 0) == 0);
  CHECK(dir.entries() == 4);  // imu1.csv, real.csv, out.csv, events.jsonl: no temporary file
}

TEST_CASE("replay into a FIFO writes the rows to its reader and leaves the FIFO", "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv", good_log(50));
  auto o = options_for(dir, imu);
  REQUIRE(::mkfifo(o.out_path.c_str(), 0600) == 0);
  // Opened before the replay, non-blocking: the writer's open does not wait, and the
  // test cannot hang when the FIFO is (wrongly) renamed away and never opened.
  const int fd = ::open(o.out_path.c_str(), O_RDONLY | O_NONBLOCK);
  REQUIRE(fd >= 0);
  std::atomic<bool> replay_done{false};
  std::string received;
  std::thread reader([&] {
    char buf[4096];
    for (;;) {
      const bool done = replay_done.load();  // before the read: the rest is in the pipe
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        received.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (done) break;
      pollfd p{fd, POLLIN, 0};
      ::poll(&p, 1, 10);
    }
  });
  io::run_replay(o);
  replay_done = true;
  reader.join();
  ::close(fd);
  struct stat st {};
  REQUIRE(::lstat(o.out_path.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  CHECK(received.rfind("t,qw,qx,qy,qz,", 0) == 0);
  CHECK(std::count(received.begin(), received.end(), '\n') == 51);
  CHECK(dir.entries() == 3);  // imu1.csv, the FIFO, events.jsonl
}

TEST_CASE("replay to /dev/fd/N writes into that descriptor and keeps what it holds", "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv", good_log(50));
  const std::string log = dir.write("log.txt", "earlier\n");
  const int fd = ::open(log.c_str(), O_WRONLY | O_APPEND);  // as a shell's `>> log.txt`
  REQUIRE(fd >= 0);
  auto o = options_for(dir, imu);
  o.out_path = "/dev/fd/" + std::to_string(fd);  // a symlink into /proc/self/fd
  io::run_replay(o);
  ::close(fd);
  const std::string text = test::slurp(log);
  CHECK(text.rfind("earlier\nt,qw,qx,qy,qz,", 0) == 0);
  CHECK(std::count(text.begin(), text.end(), '\n') == 52);
  CHECK(dir.entries() == 3);  // imu1.csv, log.txt, events.jsonl
}

TEST_CASE("replay ignores the columns after mz, whatever they hold", "[replay]") {
  test::TempDir dir;
  const std::string imu = dir.write("imu1.csv",
                                    "t,ax,ay,az,gx,gy,gz,mx,my,mz,temp,flags,\n"  // trailing comma
                                    "0.000,0,0,-9.8,0,0,0,0.2,0,0.4,25,abc,\n"
                                    "0.005,0,0,-9.8,0,0,0,0.2,0,0.4,,,\n"
                                    "0.010,0,0,-9.8,0,0,0,0.2,0,0.4\n"  // the ten only
                                    "0.015,0,0,-9.8,0,0,0,0.2,0,0.4,25,ok,x,beyond the header\n");
  io::run_replay(options_for(dir, imu));
  CHECK(output_rows(dir) == 4);
  const std::string short_row = dir.write("short.csv",
                                          "t,ax,ay,az,gx,gy,gz,mx,my,mz,temp\n"
                                          "0.000,0,0,-9.8,0,0,0,0.2,0,0.4,25\n"
                                          "0.005,0,0,-9.8,0,0,0,0.2,0\n");  // line 3: no mz
  CHECK_THAT(replay_error(dir, short_row),
             Catch::Contains("short.csv:3: truncated line: 9 fields, at least 10 needed"));
}

TEST_CASE("attitude files keep their further columns: numbers where they hold one, else nan",
          "[replay]") {
  test::TempDir dir;
  const std::string path = dir.write("truth.csv",
                                     "t,qw,qx,qy,qz,moving,note,\n"
                                     "0.0,1,0,0,0,1,takeoff,\n"
                                     "0.1,1,0,0,0\n");
  std::vector<std::string> names;
  const std::vector<io::AttitudeRow> rows = io::read_attitude_log(path, &names);
  REQUIRE(rows.size() == 2);
  CHECK(names == std::vector<std::string>{"moving", "note", ""});
  REQUIRE(rows[0].extra.size() == 3);
  CHECK(rows[0].extra[0] == 1.0);
  CHECK(std::isnan(rows[0].extra[1]));
  CHECK(std::isnan(rows[1].extra[0]));
}

TEST_CASE("replay says a comment line is one, naming the line", "[replay][errors]") {
  test::TempDir dir;
  std::string text = good_log(2);
  text += "# IMU re-seated here\n";  // line 4
  text += "0.010000,0,0,-9.8,0,0,0,0.2,0,0.4\n";
  const std::string imu = dir.write("imu1.csv", text);
  CHECK_THAT(replay_error(dir, imu), Catch::Contains("imu1.csv:4: a comment line"));
}

TEST_CASE("replay names the magnetometer column that is infinite or alone in being nan",
          "[replay][errors]") {
  test::TempDir dir;
  const std::string inf =
      dir.write("inf.csv", good_log(2) + "0.010000,0,0,-9.8,0,0,0,0.2,inf,0.4\n");  // line 4
  CHECK_THAT(replay_error(dir, inf), Catch::Contains("inf.csv:4: column 'my' is infinite"));
  const std::string partly =
      dir.write("partly.csv", good_log(2) + "0.010000,0,0,-9.8,0,0,0,0.2,0,nan\n");
  CHECK_THAT(replay_error(dir, partly),
             Catch::Contains("partly.csv:4: column 'mz' is nan but 'mx' is not"));
}

TEST_CASE("replay names the mode whose number of logs does not match", "[replay][errors]") {
  test::TempDir dir;
  auto o = options_for(dir, dir.write("imu1.csv", good_log(3)));
  o.mode = VoteMode::kDuplex;
  CHECK_THROWS_WITH(io::run_replay(o), "mode duplex needs 2 --imu files, got 1");
  CHECK(std::string(to_string(VoteMode::kTriplexUkf)) == "triplex-ukf");
}
