// Fault injection: each fault changes exactly the samples and axes it names, by the
// amount it names, against the same seed without the fault.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ftimu/sim/flight.hpp"

using namespace ftimu;
using namespace ftimu::sim;

namespace {

using Run = std::vector<FlightStep>;

Run run(const Scenario& s) {
  Flight f(s);
  Run out;
  out.reserve(static_cast<std::size_t>(f.sample_count()));
  FlightStep step;
  while (f.next(step)) out.push_back(step);
  return out;
}

Scenario base() {
  Scenario s;
  s.imus = 3;
  s.seed = 11;
  s.duration = 30.0;
  return s;
}

Vec3& pick(ImuSample& x, Sensor s) {
  return s == Sensor::kAccel ? x.accel : s == Sensor::kGyro ? x.gyro : x.mag;
}

// Checks that `faulty` equals `clean` everywhere except unit `unit`, sensor `sensor`,
// axes in `axes`, rows with t in [t0, t1); there `expect(t, clean_value, faulty_value)`.
template <typename F>
void compare(const Run& clean, const Run& faulty, int unit, Sensor sensor, std::vector<int> axes,
             double t0, double t1, F expect) {
  REQUIRE(clean.size() == faulty.size());
  int changed_rows = 0;
  for (std::size_t k = 0; k < clean.size(); ++k) {
    for (int u = 0; u < 3; ++u) {
      ImuSample c = *clean[k].imu[static_cast<std::size_t>(u)];
      ImuSample f = *faulty[k].imu[static_cast<std::size_t>(u)];
      const double t = ns_to_seconds(c.t_ns);
      const bool in = u == unit && t >= t0 && t < t1 && (sensor != Sensor::kMag || c.mag_valid);
      for (Sensor s : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag}) {
        for (int i = 0; i < 3; ++i) {
          const bool named =
              in && s == sensor && std::find(axes.begin(), axes.end(), i) != axes.end();
          if (named) {
            expect(t, pick(c, s)[i], pick(f, s)[i]);
            ++changed_rows;
          } else {
            REQUIRE(pick(c, s)[i] == pick(f, s)[i]);
          }
        }
      }
      REQUIRE(c.mag_valid == f.mag_valid);
    }
  }
  CHECK(changed_rows > 0);
}

}  // namespace

TEST_CASE("sim fault: bias adds A (accelerometer in g) from t_f on, on the named axis only",
          "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=2,sensor=accel,axis=x,type=bias,t=10,value=0.2"));
  compare(clean, run(s), 1, Sensor::kAccel, {0}, 10.0, 1e9, [](double, double c, double f) {
    REQUIRE(f - c == Approx(0.2 * kStandardGravity).margin(1e-9));
  });
}

TEST_CASE("sim fault: bias with t_end clears at t_end", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=1,sensor=gyro,axis=z,type=bias,t=5,t_end=8,value=1.74"));
  compare(clean, run(s), 0, Sensor::kGyro, {2}, 5.0, 8.0,
          [](double, double c, double f) { REQUIRE(f - c == Approx(1.74).margin(1e-9)); });
}

TEST_CASE("sim fault: drift adds S·(t − t_f) (gyro in rad/s per s)", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=3,sensor=gyro,axis=y,type=drift,t=12.5,value=0.2"));
  compare(clean, run(s), 2, Sensor::kGyro, {1}, 12.5, 1e9, [](double t, double c, double f) {
    REQUIRE(f - c == Approx(0.2 * (t - 12.5)).margin(1e-9));
  });
}

TEST_CASE("sim fault: sawtooth drift resets every period (magnetometer in |M_E|)", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=1,sensor=mag,axis=z,type=sawtooth,t=4,value=0.5,period=2"));
  compare(clean, run(s), 0, Sensor::kMag, {2}, 4.0, 1e9, [](double t, double c, double f) {
    REQUIRE(f - c == Approx(0.5 * 48.0 * std::fmod(t - 4.0 + 1e-12, 2.0)).margin(1e-6));
  });
}

TEST_CASE("sim fault: zero sets the named axes to 0, and axis all names all three",
          "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=2,sensor=accel,axis=all,type=zero,t=7"));
  compare(clean, run(s), 1, Sensor::kAccel, {0, 1, 2}, 7.0, 1e9,
          [](double, double, double f) { REQUIRE(f == 0.0); });
}

TEST_CASE("sim fault: frozen holds the value at the fault time", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  double held = 0.0;
  for (const auto& st : clean) {
    if (st.truth.t_ns == seconds_to_ns(15.0)) held = st.imu[0]->gyro.x();
  }
  s.faults.push_back(parse_fault("imu=1,sensor=gyro,axis=x,type=frozen,t=15"));
  compare(clean, run(s), 0, Sensor::kGyro, {0}, 15.0, 1e9,
          [&](double, double, double f) { REQUIRE(f == held); });
}

TEST_CASE("sim fault: frozen magnetometer holds its last sample and keeps its own rate",
          "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  // 15.005 s has no magnetometer sample (100 Hz in 200 Hz rows): hold the one of 15.000 s.
  double held = 0.0;
  for (const auto& st : clean) {
    if (st.truth.t_ns == seconds_to_ns(15.0)) held = st.imu[1]->mag.y();
  }
  s.faults.push_back(parse_fault("imu=2,sensor=mag,axis=y,type=frozen,t=15.005"));
  compare(clean, run(s), 1, Sensor::kMag, {1}, 15.005, 1e9,
          [&](double, double, double f) { REQUIRE(f == held); });
}

TEST_CASE("sim fault: noise multiplies the white-noise sigma by the value", "[sim][fault]") {
  Scenario s = base();
  s.duration = 60.0;
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=1,sensor=accel,axis=y,type=noise,t=5,value=3"));
  std::vector<double> d;
  compare(clean, run(s), 0, Sensor::kAccel, {1}, 5.0, 1e9,
          [&](double, double c, double f) { d.push_back(f - c); });
  double m = 0.0, q = 0.0;
  for (double x : d) m += x;
  m /= static_cast<double>(d.size());
  for (double x : d) q += (x - m) * (x - m);
  Flight f(base());
  const double extra = f.imu_model(0).accel_sigma() * std::sqrt(3.0 * 3.0 - 1.0);
  CHECK(std::sqrt(q / static_cast<double>(d.size())) == Approx(extra).epsilon(0.03));
}

TEST_CASE("sim fault: spikes add ± amplitude at the stated average rate", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=3,sensor=gyro,axis=z,type=spikes,t=5,value=2,rate=4"));
  int spikes = 0;
  compare(clean, run(s), 2, Sensor::kGyro, {2}, 5.0, 1e9, [&](double, double c, double f) {
    if (f != c) {
      ++spikes;
      REQUIRE(std::abs(f - c) == Approx(2.0).margin(1e-9));
    }
  });
  // 25 s at 4/s: 100 expected, Poisson σ 10.
  CHECK(spikes > 65);
  CHECK(spikes < 135);
}

TEST_CASE("sim fault: dropouts remove rows (probability or period) and kept rows are untouched",
          "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=2,type=dropout,t=10,probability=0.2"));
  s.faults.push_back(parse_fault("imu=3,type=dropout,t=10,t_end=20,period=1,duration=0.25"));
  const Run faulty = run(s);
  int missing2 = 0, rows2 = 0;
  for (std::size_t k = 0; k < clean.size(); ++k) {
    const double t = ns_to_seconds(clean[k].truth.t_ns);
    REQUIRE(faulty[k].imu[0].has_value());
    if (t < 10.0) REQUIRE(faulty[k].imu[1].has_value());
    if (t >= 10.0) {
      ++rows2;
      missing2 += !faulty[k].imu[1].has_value();
    }
    const bool gap = t >= 10.0 && t < 20.0 && std::fmod(t - 10.0 + 1e-9, 1.0) < 0.25 - 1e-9;
    REQUIRE(faulty[k].imu[2].has_value() == !gap);
    for (int u = 1; u < 3; ++u) {
      if (faulty[k].imu[static_cast<std::size_t>(u)]) {
        REQUIRE(faulty[k].imu[static_cast<std::size_t>(u)]->accel ==
                clean[k].imu[static_cast<std::size_t>(u)]->accel);
      }
    }
  }
  CHECK(static_cast<double>(missing2) / rows2 == Approx(0.2).margin(0.03));
}

TEST_CASE("sim fault: a stalled link gives no rows from t_f until t_end", "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=1,type=stall,t=12,t_end=18"));
  const Run faulty = run(s);
  for (std::size_t k = 0; k < clean.size(); ++k) {
    const double t = ns_to_seconds(clean[k].truth.t_ns);
    const bool stalled = t >= 12.0 && t < 18.0;
    REQUIRE(faulty[k].imu[0].has_value() == !stalled);
    if (!stalled) REQUIRE(faulty[k].imu[0]->gyro == clean[k].imu[0]->gyro);
  }
}

TEST_CASE("sim fault: two faults at the same instant on two units each act on their own unit",
          "[sim][fault]") {
  Scenario s = base();
  const Run clean = run(s);
  s.faults.push_back(parse_fault("imu=1,sensor=gyro,axis=x,type=bias,t=10,value=1.74"));
  s.faults.push_back(parse_fault("imu=3,sensor=gyro,axis=x,type=bias,t=10,value=-1.0"));
  const Run faulty = run(s);
  for (std::size_t k = 0; k < clean.size(); ++k) {
    const bool on = ns_to_seconds(clean[k].truth.t_ns) >= 10.0;
    REQUIRE(faulty[k].imu[0]->gyro.x() - clean[k].imu[0]->gyro.x() ==
            Approx(on ? 1.74 : 0.0).margin(1e-9));
    REQUIRE(faulty[k].imu[1]->gyro == clean[k].imu[1]->gyro);
    REQUIRE(faulty[k].imu[2]->gyro.x() - clean[k].imu[2]->gyro.x() ==
            Approx(on ? -1.0 : 0.0).margin(1e-9));
  }
}

TEST_CASE("sim fault: fault strings parse, print back and name what is wrong", "[sim][fault]") {
  const FaultSpec f = parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74");
  CHECK(f.imu == 2);
  CHECK(f.sensor == Sensor::kGyro);
  CHECK(f.axis == FaultAxis::x);
  CHECK(f.type == FaultType::bias);
  CHECK(f.t_start == 10.0);
  CHECK(f.value == 1.74);
  CHECK(format_fault(parse_fault(format_fault(f))) == format_fault(f));
  CHECK_THROWS_WITH(parse_fault("imu=2,sensor=gyro,axis=q,type=bias,t=1"), Catch::Contains("axis"));
  CHECK_THROWS_WITH(parse_fault("imu=2,sensor=baro,axis=x,type=bias,t=1"),
                    "--fault: sensor must be accel, gyro, mag or link");
  for (const SettingChoice<Sensor>& c : kSensorNames)
    CHECK(choice_value<Sensor>(to_string(c.value)) == c.value);
  CHECK_THROWS_WITH(parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=1,colour=red"),
                    Catch::Contains("colour"));
  CHECK_THROWS_WITH(parse_fault("imu=2,sensor=gyro,axis=x,type=bias"), Catch::Contains("t"));
  FaultSpec bad = parse_fault("imu=4,sensor=accel,axis=x,type=noise,t=1,value=0.5");
  const auto issues = validate_fault(bad, 3);
  REQUIRE(issues.size() == 2);
  CHECK(issues[0].key == "imu");
  CHECK(issues[1].key == "value");
}
