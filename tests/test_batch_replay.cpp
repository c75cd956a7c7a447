// Many flights through the offline pipeline at once (batch_replay.hpp, issue 21 item 2):
// each flight's outputs are those of a replay of that flight alone, whatever the
// number of jobs; a bad flight is its row's error and the others are replayed; the
// flights are found in folders, folders of folders and lists, and named so that no
// two write one folder.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "flight_logs.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/batch_replay.hpp"
#include "ftimu/io/replay/flight_folders.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ftimu::test::slurp;
using ftimu::test::TempDir;

namespace {

// A simulated hover of `imus` IMUs as `root`/`folder`/imu1.csv ... (write_flight's logs).
void add_flight(const TempDir& root, const std::string& folder, int imus,
                const std::vector<ftimu::sim::FaultSpec>& faults = {}) {
  TempDir logs;
  fs::create_directories(root.file(folder));
  for (const std::string& log : ftimu::test::write_flight(logs, imus, faults, 6.0))
    fs::copy_file(log, fs::path(root.file(folder)) / fs::path(log).filename());
}

std::vector<std::string> names(const std::vector<ftimu::io::BatchFlight>& flights) {
  std::vector<std::string> out;
  for (const auto& f : flights) out.push_back(f.name);
  return out;
}

ftimu::sim::FaultSpec gyro_bias_on_imu2() {
  ftimu::sim::FaultSpec f;
  f.imu = 2;
  f.sensor = ftimu::Sensor::kGyro;
  f.type = ftimu::sim::FaultType::bias;
  f.axis = ftimu::sim::FaultAxis::x;
  f.value = 1.74;
  f.t_start = 3.0;
  return f;
}

}  // namespace

TEST_CASE("batch replay: a batch writes for each flight what a replay of that flight alone writes",
          "[batch_replay]") {
  TempDir data, out1, out2, single;
  add_flight(data, "day1/hover", 2, {gyro_bias_on_imu2()});
  add_flight(data, "day1/calm", 2);
  add_flight(data, "day2/triple", 3);
  ftimu::io::BatchOptions o;
  o.flights = ftimu::io::find_batch_flights({data.file("")}, {});
  REQUIRE(names(o.flights) == std::vector<std::string>{"day1/calm", "day1/hover", "day2/triple"});
  o.out_dir = out1.file("");
  o.jobs = 1;
  const auto results = ftimu::io::run_batch(o);
  o.out_dir = out2.file("");
  o.jobs = 3;
  ftimu::io::run_batch(o);
  REQUIRE(results.size() == 3);
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ftimu::io::BatchResult& r = results[k];
    INFO(r.name);
    REQUIRE(r.error.empty());
    ftimu::io::ReplayOptions alone;
    alone.imu_paths = o.flights[k].imu_paths;
    alone.mode = ftimu::io::default_replay_mode(alone.imu_paths.size());
    alone.out_path = single.file("attitude.csv");
    alone.events_path = single.file("events.jsonl");
    ftimu::io::run_replay(alone);
    for (const char* file : {"attitude.csv", "events.jsonl"}) {
      const std::string batch_text = slurp((fs::path(out1.file(r.name)) / file).string());
      CHECK(batch_text == slurp(single.file(file)));
      CHECK(batch_text == slurp((fs::path(out2.file(r.name)) / file).string()));
    }
  }
  CHECK(results[2].mode == ftimu::VoteMode::kTriplexUkf);
  // The faulty flight's row names its isolation; the summaries do not depend on the jobs.
  REQUIRE(results[1].summary.isolations.size() == 1);
  CHECK(results[1].summary.isolations[0].imu == 2);
  const std::string csv = slurp(out1.file("summary.csv"));
  CHECK(csv == slurp(out2.file("summary.csv")));
  CHECK(slurp(out1.file("summary.jsonl")) == slurp(out2.file("summary.jsonl")));
  CHECK_THAT(csv, Catch::StartsWith("flight,result,mode,logs,rows_in,rows_out,duration_s,"));
  CHECK_THAT(csv, Catch::Contains("\nday1/hover,ok,duplex,2,") && Catch::Contains(",1,0,3.") &&
                      Catch::Contains(",gyro,2,"));
  CHECK_THAT(slurp(out1.file("summary.jsonl")),
             Catch::Contains("\"flight\": \"day1/hover\"") &&
                 Catch::Contains("\"sensor\": \"gyro\", \"imu\": 2}"));
}

TEST_CASE(
    "a flight with a bad line is its row's error, named by file and line, and the "
    "others are replayed",
    "[batch_replay]") {
  TempDir data, out;
  add_flight(data, "good", 2);
  add_flight(data, "bad", 2);
  {
    // Line 100 of IMU 2's log made unreadable.
    std::string text = slurp(data.file("bad/imu2.csv"));
    std::size_t at = 0;
    for (int line = 1; line < 100; ++line) at = text.find('\n', at) + 1;
    text.replace(at, text.find(',', at) - at, "1.5x");
    data.write("bad/imu2.csv", text);
  }
  ftimu::io::BatchOptions o;
  o.flights = ftimu::io::find_batch_flights({data.file("")}, {});
  o.out_dir = out.file("");
  o.jobs = 2;
  const auto results = ftimu::io::run_batch(o);
  REQUIRE(results.size() == 2);
  CHECK_THAT(results[0].error, Catch::Contains(data.file("bad/imu2.csv") + ":100:"));
  CHECK(results[1].error.empty());
  CHECK(results[1].summary.rows_out > 1000);
  CHECK_FALSE(fs::exists(out.file("bad")));  // nothing of it is left, not even its folder
  CHECK(fs::exists(out.file("good/attitude.csv")));
  const std::string csv = slurp(out.file("summary.csv"));
  CHECK_THAT(csv, Catch::Contains("\nbad,error,duplex,2,") && Catch::Contains(":100: ") &&
                      Catch::Contains("\ngood,ok,duplex,2,"));
  CHECK_THAT(slurp(out.file("summary.jsonl")),
             Catch::Contains("{\"flight\": \"bad\", \"result\": \"error\""));
}

TEST_CASE(
    "batch replay: flights are found in a folder, a folder of folders and a list, named below them",
    "[batch_replay]") {
  TempDir data;
  add_flight(data, "site/a", 2);
  add_flight(data, "site/b", 2);
  add_flight(data, "other/a", 2);
  // A flight folder given itself is named by its own name.
  CHECK(names(ftimu::io::find_batch_flights({data.file("site/a")}, {})) ==
        std::vector<std::string>{"a"});
  CHECK(names(ftimu::io::find_batch_flights({data.file("site")}, {})) ==
        std::vector<std::string>{"a", "b"});
  // Two flights that would write one output folder are refused, naming both.
  CHECK_THROWS_WITH(ftimu::io::find_batch_flights({data.file("site"), data.file("other")}, {}),
                    Catch::Contains(data.file("other/a")) && Catch::Contains("'a'") &&
                        Catch::Contains(data.file("site/a")));
  // A list: comments and blank lines skipped, entries relative to the list's folder.
  const std::string list = data.write("flights.txt", "# the good days\n\nsite/b\n  other/a  \n");
  const auto listed = ftimu::io::find_batch_flights({list}, {});
  CHECK(names(listed) == std::vector<std::string>{"site/b", "other/a"});
  REQUIRE(listed[0].imu_paths.size() == 2);
  CHECK(listed[0].imu_paths[1] == data.file("site/b/imu2.csv"));
  const std::string bad_list = data.write("bad.txt", "site/a\nsite/c\n");
  CHECK_THROWS_WITH(ftimu::io::find_batch_flights({bad_list}, {}),
                    Catch::StartsWith(bad_list + ":2: 'site/c' is not a folder"));
  CHECK_THROWS_WITH(ftimu::io::find_batch_flights({data.file("nowhere")}, {}),
                    Catch::Contains("not a directory"));
}

TEST_CASE(
    "a folder of four IMU logs is replayed with the logs --imus picks, and refused "
    "without",
    "[batch_replay]") {
  TempDir data;
  add_flight(data, "quad", 3);  // the simulator flies up to three: a fourth log copied
  fs::copy_file(data.file("quad/imu1.csv"), data.file("quad/imu4.csv"));
  CHECK_THROWS_WITH(ftimu::io::find_batch_flights({data.file("quad")}, {}),
                    Catch::Contains("holds 4 IMU logs") && Catch::Contains("--imus"));
  const auto picked = ftimu::io::find_batch_flights({data.file("quad")}, {4, 2});
  REQUIRE(picked.size() == 1);
  CHECK(picked[0].imu_paths ==
        std::vector<std::string>{data.file("quad/imu4.csv"), data.file("quad/imu2.csv")});
  CHECK_THROWS_WITH(ftimu::io::find_batch_flights({data.file("quad")}, {1, 5}),
                    Catch::Contains("has no imu5.csv.gz"));
}

TEST_CASE("batch replay: the summary table quotes a field that holds a comma or a quote",
          "[batch_replay]") {
  ftimu::io::BatchResult r;
  r.name = "flight, \"one\"";
  r.imu_paths = {"a.csv", "b.csv"};
  r.mode = ftimu::VoteMode::kDuplex;
  r.error = "a.csv:3: bad";
  const std::string csv = ftimu::io::batch_summary_csv({r});
  CHECK_THAT(csv,
             Catch::EndsWith("\n\"flight, \"\"one\"\"\",error,duplex,2,,,,,,,,,,,,,,a.csv:3: bad"));
  CHECK(ftimu::io::batch_summary_jsonl({r}) ==
        "{\"flight\": \"flight, \\\"one\\\"\", \"result\": \"error\", \"mode\": \"duplex\", "
        "\"imus\": [\"a.csv\", \"b.csv\"], \"error\": \"a.csv:3: bad\"}");
}
