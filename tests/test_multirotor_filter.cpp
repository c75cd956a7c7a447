// The single-IMU filter on a real quadrotor (four Xsens DOTs on a DJI Phantom 4, Hurwitz
// and Klein, arXiv:2310.13452, CC BY 4.0; tests/data/README.md): mounted within 2° of each
// other, the four units' filters must agree on the tilt. In the Phantom's slaloms, banked
// ±25° for 0.6 s at a time, every raw accelerometer sample reads "level"; the filters
// parted by 12-18° (median) before the prefilter's start, trust and lag were modelled
// (accel_prefilter.hpp; docs/BENCHMARKS.md §1 measures them against a reference attitude
// made from the flights, tools/multirotor_reference.py).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"

using namespace ftimu;

namespace {

double deg(double rad) {
  return rad * 180.0 / kPi;
}

// Median and 95th percentile over the flight from 5 s on of the largest tilt difference
// between any two of its IMUs' filters (each IMU's rows paired by time stamp).
std::array<double, 2> tilt_spread(const std::string& name) {
  const io::RecordedFlight f =
      io::load_recorded_flight(io::default_data_dir() + "/ansfl-mimu/" + name, name);
  REQUIRE(f.imus.size() == 4);
  const Config config;
  std::array<AttitudeFilter, 4> filters{
      AttitudeFilter(config.filter), AttitudeFilter(config.filter), AttitudeFilter(config.filter),
      AttitudeFilter(config.filter)};
  std::array<std::size_t, 4> next{};
  std::vector<double> spread;
  const std::int64_t from = f.imus[0].front().t_ns + seconds_to_ns(5.0);
  for (const ImuSample& s0 : f.imus[0]) {
    std::array<Quat, 4> q;
    bool all = true;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& log = f.imus[i];
      while (next[i] < log.size() && log[next[i]].t_ns <= s0.t_ns) filters[i].step(log[next[i]++]);
      all = all && filters[i].initialized();
      q[i] = filters[i].estimate().q;
    }
    if (!all || s0.t_ns < from) continue;
    double worst = 0.0;
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t j = i + 1; j < 4; ++j) worst = std::max(worst, tilt_between(q[i], q[j]));
    spread.push_back(worst);
  }
  REQUIRE(spread.size() > 1000);
  std::sort(spread.begin(), spread.end());
  return {spread[spread.size() / 2], spread[spread.size() * 95 / 100]};
}

}  // namespace

TEST_CASE("on a real quadrotor the four healthy units' filters agree on the tilt",
          "[attitude][data][real]") {
  for (const char* name : {"horizontal/path_1", "straight-1111"}) {
    const auto [median, p95] = tilt_spread(name);
    INFO(name << ": largest pairwise tilt difference, median " << deg(median) << "°, 95 % "
              << deg(p95) << "°");
    // Now 3.9° / 6.2° on path_1, 2.8° / 4.0° on straight-1111; before the prefilter's
    // start, trust and lag: 17.9° / 21.6° and 11.9° / 17.6°.
    CHECK(deg(median) < 5.0);
    CHECK(deg(p95) < 10.0);
  }
}
