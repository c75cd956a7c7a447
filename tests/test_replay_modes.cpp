// ftimu-replay --mode duplex|triplex|triplex-ukf: the columns and the --events
// JSON Lines of docs/CONVENTIONS.md, missing rows as missed samples, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include "flight_logs.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/replay.hpp"
#include "ftimu/sim/flight.hpp"
#include "temp_dir.hpp"

using namespace ftimu;
using ftimu::test::slurp;
using ftimu::test::TempDir;
using ftimu::test::write_flight;

namespace {

io::ReplayOptions options(const std::vector<std::string>& imus, const TempDir& dir, VoteMode mode) {
  io::ReplayOptions o;
  o.imu_paths = imus;
  o.out_path = dir.file("out.csv");
  o.events_path = dir.file("events.jsonl");
  o.mode = mode;
  return o;
}

}  // namespace

TEST_CASE("replay duplex: contract columns, faulty bitmask and events", "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 2, {sim::parse_fault("imu=2,sensor=accel,axis=x,type=bias,t=5,value=0.2")});
  const auto summary = io::run_replay(options(imus, dir, VoteMode::kDuplex));
  CHECK(summary.rows_out > 1500);
  const std::string out = slurp(dir.file("out.csv"));
  CHECK(out.rfind("t,qw,qx,qy,qz,roll,pitch,yaw,p,q,r,faulty,", 0) == 0);
  std::istringstream lines(out);
  std::string line, last;
  while (std::getline(lines, line)) last = line;
  // faulty is the 12th column: IMU 2 → bit 1 → 2.
  std::vector<std::string> cols;
  std::stringstream ls(last);
  for (std::string c; std::getline(ls, c, ',');) cols.push_back(c);
  REQUIRE(cols.size() > 12);
  CHECK(cols[11] == "2");
  const std::string ev = slurp(dir.file("events.jsonl"));
  const std::regex alert(
      R"(\{"t": 5\.[0-9]+, "sensor": "accel", "from": "normal", "to": "alert", "imu": 0, "isolated": \[\]\})");
  const std::regex fault(
      R"(\{"t": 5\.[0-9]+, "sensor": "accel", "from": "alert", "to": "fault", "imu": 2, "isolated": \[2\]\})");
  CHECK(std::regex_search(ev, alert));
  CHECK(std::regex_search(ev, fault));
  // Every line is one JSON object of the contract's keys.
  std::istringstream evl(ev);
  const std::regex shape(
      R"re(\{"t": [0-9]+\.[0-9]+, "sensor": "(accel|gyro|mag|link)", "from": "[a-z]+", "to": "[a-z]+", "imu": [0-3](, "unit": [1-3])?, "isolated": \[([1-3](, [1-3]){0,2})?\]\})re");
  for (std::string l; std::getline(evl, l);) CHECK(std::regex_match(l, shape));
}

TEST_CASE("replay duplex: byte-identical output for the same input", "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 2, {sim::parse_fault("imu=1,sensor=gyro,axis=y,type=drift,t=4,value=1.0")});
  io::run_replay(options(imus, dir, VoteMode::kDuplex));
  const std::string a = slurp(dir.file("out.csv")), ea = slurp(dir.file("events.jsonl"));
  io::run_replay(options(imus, dir, VoteMode::kDuplex));
  CHECK(a == slurp(dir.file("out.csv")));
  CHECK(ea == slurp(dir.file("events.jsonl")));
  CHECK(ea.find("\"sensor\": \"gyro\", \"from\": \"alert\", \"to\": \"fault\", \"imu\": 1") !=
        std::string::npos);
}

TEST_CASE("replay: a row one IMU lacks is a missed sample, a stall is a link fault",
          "[replay_modes]") {
  TempDir dir;
  const auto imus = write_flight(dir, 2, {sim::parse_fault("imu=1,type=stall,t=4,t_end=4.5")});
  io::run_replay(options(imus, dir, VoteMode::kDuplex));
  const std::string ev = slurp(dir.file("events.jsonl"));
  CHECK(ev.find("\"sensor\": \"link\", \"from\": \"normal\", \"to\": \"alert\", \"imu\": 0, "
                "\"unit\": 1") != std::string::npos);
  CHECK(ev.find("\"sensor\": \"link\", \"from\": \"alert\", \"to\": \"fault\", \"imu\": 1, "
                "\"unit\": 1") != std::string::npos);
}

TEST_CASE("replay: logs at 200 Hz and 250 Hz pair, each judged by its own rate", "[replay_modes]") {
  // Before, the pairing took the first log's period for both: the 200 Hz IMU's link
  // automaton flapped on every fifth set and declared it faulty.
  TempDir dir;
  sim::ClockParams clock;
  clock.rate = Vec3(200.0, 250.0, 0.0);
  clock.phase = Vec3(0.0, 0.001, 0.0);
  const auto imus =
      write_flight(dir, 2, {sim::parse_fault("imu=2,sensor=gyro,axis=y,type=bias,t=6,value=1.74")},
                   8.0, 1000.0, clock);
  const auto summary = io::run_replay(options(imus, dir, VoteMode::kDuplex));
  const std::string ev = slurp(dir.file("events.jsonl"));
  INFO(ev);
  // None before the logs end (at 8 s the 250 Hz log, which ended 3 ms before, misses the
  // sample due at 8.001 s: the end of a recording, not a flapping link).
  const std::size_t link = ev.find("\"link\"");
  CHECK((link == std::string::npos || ev.rfind("{\"t\": 8.000000", link) != std::string::npos));
  CHECK(std::count(ev.begin(), ev.end(), '\n') <= 3);
  REQUIRE(summary.isolations.size() == 1);
  CHECK(summary.isolations.front().imu == 2);
  CHECK(ns_to_seconds(summary.isolations.front().t_ns) < 6.3);
  CHECK(summary.rows_out > 8 * 250);  // a set per 250 Hz frame, and the 200 Hz ones between
}

TEST_CASE("replay triplex and triplex-ukf: three logs, the far IMU flagged", "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 3, {sim::parse_fault("imu=3,sensor=mag,axis=y,type=bias,t=5,value=0.3")});
  for (VoteMode m : {VoteMode::kTriplex, VoteMode::kTriplexUkf}) {
    io::run_replay(options(imus, dir, m));
    const std::string ev = slurp(dir.file("events.jsonl"));
    CHECK(ev.find("\"sensor\": \"mag\"") != std::string::npos);
    CHECK(ev.find("\"to\": \"fault\", \"imu\": 3") != std::string::npos);
    CHECK(ev.find("\"imu\": 1}") == std::string::npos);
  }
  CHECK(io::default_replay_mode(3) == VoteMode::kTriplexUkf);
  CHECK(io::parse_replay_mode("triplex") == VoteMode::kTriplex);
  CHECK_THROWS_WITH(io::parse_replay_mode("quad"),
                    "unknown mode 'quad' (single, duplex, triplex, triplex-ukf)");
  // One table names the modes for YAML, --mode and the summaries: each name reads back.
  for (const SettingChoice<VoteMode>& c : kVoteModeNames)
    CHECK(choice_value<VoteMode>(to_string(c.value)) == c.value);
  // The mode must match the number of logs.
  CHECK_THROWS_AS(io::run_replay(options({imus[0], imus[1]}, dir, VoteMode::kTriplex)),
                  std::invalid_argument);
}

TEST_CASE("replay: single and duplex write the same timestamp identically", "[replay_modes]") {
  TempDir dir;
  // Two copies of one log: the voted sets carry exactly the log's timestamps.
  const std::vector<std::string> imus = {write_flight(dir, 1, {}, 2.0)[0], dir.file("copy.csv")};
  std::filesystem::copy_file(imus[0], imus[1]);
  auto t_column = [](const std::string& csv) {
    std::vector<std::string> t;
    std::istringstream lines(csv);
    std::string line;
    std::getline(lines, line);  // header
    while (std::getline(lines, line)) t.push_back(line.substr(0, line.find(',')));
    return t;
  };
  io::run_replay(options({imus[0]}, dir, VoteMode::kSingle));
  const std::vector<std::string> single = t_column(slurp(dir.file("out.csv")));
  io::run_replay(options(imus, dir, VoteMode::kDuplex));
  const std::vector<std::string> duplex = t_column(slurp(dir.file("out.csv")));
  REQUIRE(duplex.size() > 100);
  // Duplex starts once the voter has an output; from there on both stamp the same samples.
  const auto first = std::find(single.begin(), single.end(), duplex.front());
  REQUIRE(first != single.end());
  CHECK(std::vector<std::string>(first, first + static_cast<std::ptrdiff_t>(duplex.size())) ==
        duplex);
  CHECK(io::format_seconds(0) == "0.000000");
  CHECK(io::format_seconds(2'005'000'000) == "2.005000");
  CHECK(io::format_seconds(1'000'000'001) == "1.000000001");
  CHECK(io::format_seconds(-1'500'000) == "-0.001500");
}

namespace {

// A CSV file's data rows split into fields (header dropped).
std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(slurp(path));
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::vector<std::string> cols;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cols.push_back(c);
    rows.push_back(cols);
  }
  return rows;
}

std::int64_t ns_of(const std::string& seconds) {
  return std::llround(std::stod(seconds) * 1e9);
}

}  // namespace

TEST_CASE("replay summary: what it read, wrote and isolated, and the time in each status",
          "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 2, {sim::parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=4,value=1.0")});
  const io::ReplaySummary s = io::run_replay(options(imus, dir, VoteMode::kDuplex));
  CHECK(s.mode == VoteMode::kDuplex);
  CHECK(s.logs == 2);

  // Read: every row of both logs, over the logs' time range.
  std::size_t rows_in = 0;
  std::int64_t first = INT64_MAX, last = INT64_MIN;
  for (const std::string& imu : imus) {
    const auto rows = csv_rows(imu);
    REQUIRE(!rows.empty());
    rows_in += rows.size();
    first = std::min(first, ns_of(rows.front()[0]));
    last = std::max(last, ns_of(rows.back()[0]));
  }
  CHECK(s.rows_in == rows_in);
  CHECK(std::abs(s.first_t_ns - first) <= 1000);
  CHECK(std::abs(s.last_t_ns - last) <= 1000);

  // Isolated: IMU 2's gyro after the fault began, one entry per fault event of --events.
  REQUIRE(!s.isolations.empty());
  CHECK(s.isolations.front().sensor == Sensor::kGyro);
  CHECK(s.isolations.front().imu == 2);
  CHECK(s.isolations.front().t_ns >= 4'000'000'000);
  const std::string ev = slurp(dir.file("events.jsonl"));
  std::size_t fault_events = 0;
  for (std::size_t at = ev.find("\"to\": \"fault\""); at != std::string::npos;
       at = ev.find("\"to\": \"fault\"", at + 1))
    ++fault_events;
  CHECK(s.isolations.size() == fault_events);

  // The time in each status from the rows written (status: column 13), each row's
  // status holding until the next row; the summary also counts the start, before
  // the first row, as without valid output.
  const auto out = csv_rows(dir.file("out.csv"));
  REQUIRE(out.size() > 100);
  CHECK(s.rows_out == out.size());
  std::int64_t degraded = 0, no_output = 0;
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    const std::int64_t dt = ns_of(out[i + 1][0]) - ns_of(out[i][0]);
    if (out[i][12] == "1") degraded += dt;
    if (out[i][12] == "2") no_output += dt;
  }
  CHECK(degraded > 0);  // after the isolation, one IMU is left
  CHECK(std::abs(s.degraded_ns - degraded) <= 1000);
  CHECK(std::abs(s.no_output_ns - s.start_ns - no_output) <= 1000);
  const std::int64_t first_voted = ns_of(out.front()[0]) - s.start_ns;
  CHECK(first_voted >= s.first_t_ns);
  CHECK(first_voted - s.first_t_ns <= 10'000'000);  // within two sample periods of the start
  CHECK(std::abs(s.span_ns - (ns_of(out.back()[0]) - first_voted)) <= 1000);
}
