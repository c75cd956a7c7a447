// ftimu-replay --mode duplex|triplex|triplex-ukf: the columns and the --events
// JSON Lines of CONVENTIONS.md, missing rows as missed samples, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>

#include "ftimu/io/csv.hpp"
#include "ftimu/io/replay.hpp"
#include "ftimu/sim/flight.hpp"
#include "temp_dir.hpp"

using namespace ftimu;
using ftimu::test::slurp;
using ftimu::test::TempDir;

namespace {

// A short simulated flight written as logs, one per IMU.
std::vector<std::string> write_flight(const TempDir& dir, int imus,
                                      const std::vector<sim::FaultSpec>& faults,
                                      double duration = 8.0) {
  sim::Scenario s;
  s.seed = 77;
  s.imus = imus;
  s.duration = duration;
  s.profile.kind = sim::ProfileKind::hover;
  s.faults = faults;
  sim::Flight flight(s);
  std::vector<std::unique_ptr<io::ImuLogWriter>> w;
  std::vector<std::string> paths;
  for (int i = 0; i < imus; ++i) {
    paths.push_back(dir.file("imu" + std::to_string(i + 1) + ".csv"));
    w.push_back(std::make_unique<io::ImuLogWriter>(paths.back()));
  }
  sim::FlightStep step;
  while (flight.next(step))
    for (int i = 0; i < imus; ++i)
      if (step.imu[static_cast<std::size_t>(i)])
        w[static_cast<std::size_t>(i)]->write(*step.imu[static_cast<std::size_t>(i)]);
  for (auto& x : w) x->commit();
  return paths;
}

io::ReplayOptions options(const std::vector<std::string>& imus, const TempDir& dir,
                          io::ReplayMode mode) {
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
  const auto summary = io::run_replay(options(imus, dir, io::ReplayMode::kDuplex));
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
      R"(\{"t": 5\.[0-9]+, "sensor": "accel", "from": "normal", "to": "alert", "imu": 0\})");
  const std::regex fault(
      R"(\{"t": 5\.[0-9]+, "sensor": "accel", "from": "alert", "to": "fault", "imu": 2\})");
  CHECK(std::regex_search(ev, alert));
  CHECK(std::regex_search(ev, fault));
  // Every line is one JSON object of the contract's keys.
  std::istringstream evl(ev);
  const std::regex shape(
      R"re(\{"t": [0-9]+\.[0-9]+, "sensor": "(accel|gyro|mag|link)", "from": "[a-z]+", "to": "[a-z]+", "imu": [0-3](, "unit": [1-3])?\})re");
  for (std::string l; std::getline(evl, l);) CHECK(std::regex_match(l, shape));
}

TEST_CASE("replay duplex: byte-identical output for the same input", "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 2, {sim::parse_fault("imu=1,sensor=gyro,axis=y,type=drift,t=4,value=1.0")});
  io::run_replay(options(imus, dir, io::ReplayMode::kDuplex));
  const std::string a = slurp(dir.file("out.csv")), ea = slurp(dir.file("events.jsonl"));
  io::run_replay(options(imus, dir, io::ReplayMode::kDuplex));
  CHECK(a == slurp(dir.file("out.csv")));
  CHECK(ea == slurp(dir.file("events.jsonl")));
  CHECK(ea.find("\"sensor\": \"gyro\", \"from\": \"alert\", \"to\": \"fault\", \"imu\": 1") !=
        std::string::npos);
}

TEST_CASE("replay: a row one IMU lacks is a missed sample, a stall is a link fault",
          "[replay_modes]") {
  TempDir dir;
  const auto imus = write_flight(dir, 2, {sim::parse_fault("imu=1,type=stall,t=4,t_end=4.5")});
  io::run_replay(options(imus, dir, io::ReplayMode::kDuplex));
  const std::string ev = slurp(dir.file("events.jsonl"));
  CHECK(ev.find("\"sensor\": \"link\", \"from\": \"normal\", \"to\": \"alert\", \"imu\": 0, "
                "\"unit\": 1") != std::string::npos);
  CHECK(ev.find("\"sensor\": \"link\", \"from\": \"alert\", \"to\": \"fault\", \"imu\": 1, "
                "\"unit\": 1") != std::string::npos);
}

TEST_CASE("replay triplex and triplex-ukf: three logs, the far IMU flagged", "[replay_modes]") {
  TempDir dir;
  const auto imus =
      write_flight(dir, 3, {sim::parse_fault("imu=3,sensor=mag,axis=y,type=bias,t=5,value=0.3")});
  for (io::ReplayMode m : {io::ReplayMode::kTriplex, io::ReplayMode::kTriplexUkf}) {
    io::run_replay(options(imus, dir, m));
    const std::string ev = slurp(dir.file("events.jsonl"));
    CHECK(ev.find("\"sensor\": \"mag\"") != std::string::npos);
    CHECK(ev.find("\"to\": \"fault\", \"imu\": 3") != std::string::npos);
    CHECK(ev.find("\"imu\": 1}") == std::string::npos);
  }
  CHECK(io::default_replay_mode(3) == io::ReplayMode::kTriplexUkf);
  CHECK(io::parse_replay_mode("triplex") == io::ReplayMode::kTriplex);
  // The mode must match the number of logs.
  CHECK_THROWS_AS(io::run_replay(options({imus[0], imus[1]}, dir, io::ReplayMode::kTriplex)),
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
  io::run_replay(options({imus[0]}, dir, io::ReplayMode::kSingle));
  const std::vector<std::string> single = t_column(slurp(dir.file("out.csv")));
  io::run_replay(options(imus, dir, io::ReplayMode::kDuplex));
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
