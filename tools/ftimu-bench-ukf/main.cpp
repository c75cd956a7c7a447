// ftimu-bench-ukf: nanoseconds per attitude-UKF step (predict + innovation +
// update) and per plain predict, median over many batches. A program, not a test:
//   ftimu-bench-ukf [--batches N] [--steps N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/sim/flight.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-ukf [--batches N] [--steps N]\n"
    "  --batches N  timed batches, the median is printed (default 201)\n"
    "  --steps N    filter steps per batch (default 2000)\n";

// A realistic 200 Hz stream: the simulator's paper flight (three manoeuvres,
// rotor vibration, MEMS errors), one IMU, repeated with shifted time.
std::vector<ftimu::ImuSample> make_stream(std::size_t n) {
  ftimu::sim::Scenario scenario;
  scenario.imus = 1;
  scenario.seed = 42;
  scenario.profile.ground_time = 0.0;  // in the air from the first sample: the flying step
  ftimu::sim::Flight flight(scenario);
  std::vector<ftimu::ImuSample> out;
  ftimu::sim::FlightStep step;
  while (out.size() < n && flight.next(step))
    if (step.imu[0]) out.push_back(*step.imu[0]);
  return out;
}

template <class F>
double median_ns_per_step(int batches, std::size_t steps, F&& run_batch) {
  std::vector<double> per_step;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    run_batch();
    const auto t1 = std::chrono::steady_clock::now();
    per_step.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                       static_cast<double>(steps));
  }
  std::sort(per_step.begin(), per_step.end());
  return per_step[per_step.size() / 2];
}

int run(ftimu::cli::Args& args) {
  int batches = 201;
  std::size_t steps = 2000;
  while (args.next()) {
    if (args.is("--batches"))
      batches = static_cast<int>(args.integer(1, 1000000));
    else if (args.is("--steps"))
      steps = static_cast<std::size_t>(args.integer(1, 10000000));
    else
      args.unknown();
  }
  const std::vector<ftimu::ImuSample> stream = make_stream(steps + 1);
  if (stream.size() < steps + 1) {
    std::fprintf(stderr, "ftimu-bench-ukf: the flight has only %zu samples\n", stream.size());
    return ftimu::cli::kExitFailure;
  }
  ftimu::AttitudeFilter filter;
  filter.step(stream[0]);  // initialise
  std::int64_t offset = 0;
  const std::int64_t span = stream[steps].t_ns;
  double sink = 0.0;
  // Full step, accelerometer + magnetometer (the joint 4-D update).
  const double full = median_ns_per_step(batches, steps, [&] {
    for (std::size_t i = 1; i <= steps; ++i) {
      ftimu::ImuSample s = stream[i];
      s.t_ns += offset;
      sink += filter.step(s).q.w();
    }
    offset += span;
  });
  // Full step, accelerometer only (rows without a magnetometer sample).
  const double accel_only = median_ns_per_step(batches, steps, [&] {
    for (std::size_t i = 1; i <= steps; ++i) {
      ftimu::ImuSample s = stream[i];
      s.t_ns += offset;
      s.mag_valid = false;
      sink += filter.step(s).q.w();
    }
    offset += span;
  });
  // Plain predict (the filter's gyro propagation of the sigma points, eqs. 14-17),
  // each batch from the state the full steps left, so the covariance stays realistic.
  const ftimu::AttitudeFilter settled = filter;
  ftimu::AttitudeFilter predicting = settled;
  const double predict = median_ns_per_step(batches, steps, [&] {
    predicting = settled;
    for (std::size_t i = 1; i <= steps; ++i) {
      ftimu::ImuSample s = stream[i];
      s.t_ns += offset;
      predicting.predict(s);
      sink += predicting.state().ukf.x.q.view().w();
    }
  });
  std::printf("attitude UKF, median of %d batches of %zu steps:\n", batches, steps);
  std::printf("  full step (predict + innovation + update), accel + mag: %8.1f ns\n", full);
  std::printf("  full step, accel only:                                 %8.1f ns\n", accel_only);
  std::printf("  predict only:                                          %8.1f ns\n", predict);
  const ftimu::AttitudeFilterCounters& c = filter.counters();
  std::printf(
      "(checksum %.3f; over the run: %u Cholesky repairs, %u covariance resets, %u accel gated)\n",
      sink, c.ukf.cholesky_repairs, c.ukf.covariance_resets, c.accel_gated);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-ukf", kUsage, argc, argv, run);
}
