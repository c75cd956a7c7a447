// Scenario YAML: examples load, the echo reproduces the run, errors name line:col.
#include <catch2/catch.hpp>

#include <string>

#include "ftimu/io/sim/sim_scenario.hpp"
#include "ftimu/sim/flight.hpp"

using namespace ftimu;
using namespace ftimu::sim;
using ftimu::io::parse_sim_scenario;
using ftimu::io::ScenarioError;

namespace {

std::vector<std::string> errors_of(const std::string& yaml) {
  try {
    parse_sim_scenario(yaml, "s.yaml");
  } catch (const ScenarioError& e) {
    return e.errors();
  }
  return {};
}

bool same_run(const Scenario& a, const Scenario& b) {
  Flight fa(a), fb(b);
  FlightStep x, y;
  while (fa.next(x)) {
    if (!fb.next(y)) return false;
    for (std::size_t u = 0; u < x.imu.size(); ++u) {
      if (x.imu[u].has_value() != y.imu[u].has_value()) return false;
      if (x.imu[u] && (x.imu[u]->accel != y.imu[u]->accel || x.imu[u]->gyro != y.imu[u]->gyro ||
                       x.imu[u]->mag != y.imu[u]->mag)) {
        return false;
      }
    }
  }
  return !fb.next(y);
}

}  // namespace

TEST_CASE("sim scenario: the example scenarios in config/sim load and fly", "[sim][scenario]") {
  for (const char* name : {"paper_gyro_bias.yaml", "waypoints.yaml"}) {
    INFO(name);
    const Scenario s = io::load_sim_scenario(std::string(FTIMU_SOURCE_DIR) + "/config/sim/" + name);
    Flight f(s);
    FlightStep step;
    std::int64_t n = 0;
    while (f.next(step)) ++n;
    CHECK(n == f.sample_count());
    CHECK(!s.faults.empty());
  }
  const Scenario w =
      io::load_sim_scenario(std::string(FTIMU_SOURCE_DIR) + "/config/sim/waypoints.yaml");
  REQUIRE(w.profile.kind == ProfileKind::setpoints);
  CHECK(w.profile.setpoints.size() == 10);
  CHECK(!w.profile.setpoints[2].roll.has_value());
  CHECK(*w.profile.setpoints[6].yaw_rate == 30.0);
  CHECK(w.wind.mean == Vec3(2.0, -1.0, 0.0));
}

TEST_CASE("sim scenario: the echoed scenario reads back as the same scenario and the same samples",
          "[sim][scenario]") {
  Scenario s;
  s.seed = 123456789012345ull;
  s.imus = 3;
  s.rate = 250.0;
  s.profile.kind = ProfileKind::setpoints;
  s.profile.setpoints = {{0.0, 0.0, 0.0, 0.0, {}, {}, {}}, {2.5, 10.0, {}, 30.0, {}, {}, 12.5}};
  s.imu.gyro_lpf = 92.0;
  s.vibration.accel_1p = Vec3(0.1, 0.2, 0.3);
  s.faults.push_back(
      parse_fault("imu=3,sensor=mag,axis=all,type=sawtooth,t=1.1,value=0.3,period=0.7"));
  s.faults.push_back(parse_fault("imu=2,type=dropout,t=0.5,t_end=2,period=0.2,duration=0.05"));
  const Scenario r = resolve(s);
  const std::string yaml = io::sim_scenario_to_yaml(r);
  const Scenario back = parse_sim_scenario(yaml, "echo.yaml");
  CHECK(io::sim_scenario_to_yaml(back) == yaml);
  CHECK(back.seed == s.seed);
  CHECK(back.imu.accel_noise_density == r.imu.accel_noise_density);  // bit for bit
  CHECK(same_run(r, back));
}

TEST_CASE("sim scenario: an unknown key is reported with line:col and key path",
          "[sim][scenario]") {
  const auto e = errors_of("seed: 3\nimu:\n  gyro_lfp: 41\n");
  REQUIRE(e.size() == 1);
  CHECK(e[0].find("s.yaml:3:3: imu.gyro_lfp: unknown key") == 0);
  CHECK(e[0].find("gyro_lpf") != std::string::npos);  // lists the known keys
}

TEST_CASE(
    "sim scenario: wrong types and out-of-range values are all collected, each at its line:col",
    "[sim][scenario]") {
  const std::string yaml =
      "seed: -4\n"                                                // 1
      "rate: fast\n"                                              // 2
      "profile:\n"                                                // 3
      "  type: loop\n"                                            // 4
      "imu:\n"                                                    // 5
      "  accel_lpf: -3\n"                                         // 6
      "vibration:\n"                                              // 7
      "  accel_1p: [1, 2]\n"                                      // 8
      "faults:\n"                                                 // 9
      "  - {imu: 2, sensor: gyro, axis: w, type: bias, t: 1}\n";  // 10
  const auto e = errors_of(yaml);
  REQUIRE(e.size() == 6);
  CHECK(e[0].find("s.yaml:1:7: seed:") == 0);
  CHECK(e[1].find("s.yaml:2:7: rate: expected a finite number") == 0);
  CHECK(e[2].find("s.yaml:4:9: profile.type:") == 0);
  CHECK(e[3].find("s.yaml:8:13: vibration.accel_1p: expected a list of 3 numbers") == 0);
  CHECK(e[4].find("s.yaml:10:34: faults[0].axis:") == 0);
  // accel_lpf = -3 is well typed: its range is checked too, after the type errors; the
  // fault with the bad axis gets no second message.
  CHECK(e[5].find("s.yaml:6:3: imu.accel_lpf: -3 is out of range") == 0);
  const auto r = errors_of("imu:\n  accel_lpf: -3\nfaults:\n  - {imu: 5, type: stall, t: 1}\n");
  REQUIRE(r.size() == 2);
  CHECK(r[0].find("s.yaml:2:3: imu.accel_lpf: -3 is out of range") == 0);
  CHECK(r[1].find("s.yaml:4:6: faults[0].imu: must be between 1 and 2") == 0);
}

TEST_CASE("sim scenario: a missing required fault key and bad YAML are reported with position",
          "[sim][scenario]") {
  const auto e = errors_of("faults:\n  - {imu: 1, sensor: accel, type: bias, t: 2}\n");
  REQUIRE(e.size() == 1);
  CHECK(e[0].find("s.yaml:2:5: faults[0]: missing key axis") == 0);
  const auto y = errors_of("profile: [\n");
  REQUIRE(y.size() == 1);
  CHECK(y[0].find("s.yaml:") == 0);
  CHECK(y[0].find("not valid YAML") != std::string::npos);
  CHECK_THROWS_AS(io::load_sim_scenario("/nonexistent/x.yaml"), ScenarioError);
}
