// ftimu-bench-ukf: nanoseconds per attitude-UKF step (predict + innovation +
// update) and per plain predict, median over many batches. A program, not a test:
//   ftimu-bench-ukf [--batches N] [--steps N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "ftimu/core/attitude_filter.hpp"

namespace {

// A deterministic 200 Hz stream: slow coning motion, noise, magnetometer every row.
std::vector<ftimu::ImuSample> make_stream(std::size_t n) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<ftimu::ImuSample> out(n);
  const ftimu::Vec3 field(0.22, 0.02, 0.41);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 0.005;
    const ftimu::Quat q = ftimu::quat_from_euler_zyx(0.3 * std::sin(0.5 * t), 0.2 * std::cos(0.4 * t), 0.1 * t);
    ftimu::ImuSample& s = out[i];
    s.t_ns = ftimu::seconds_to_ns(t);
    s.gyro = ftimu::Vec3(0.15 * std::cos(0.5 * t), -0.08 * std::sin(0.4 * t), 0.1) +
             0.002 * ftimu::Vec3(noise(rng), noise(rng), noise(rng));
    s.accel = ftimu::earth_to_body(q) * ftimu::Vec3(0, 0, -9.80665) + 0.05 * ftimu::Vec3(noise(rng), noise(rng), noise(rng));
    s.mag = ftimu::earth_to_body(q) * field + 0.002 * ftimu::Vec3(noise(rng), noise(rng), noise(rng));
    s.mag_valid = true;
  }
  return out;
}

template <class F>
double median_ns_per_step(int batches, std::size_t steps, F&& run_batch) {
  std::vector<double> per_step;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    run_batch();
    const auto t1 = std::chrono::steady_clock::now();
    per_step.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(steps));
  }
  std::sort(per_step.begin(), per_step.end());
  return per_step[per_step.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int batches = 201;
  std::size_t steps = 2000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--batches") batches = std::atoi(argv[i + 1]);
    else if (a == "--steps") steps = static_cast<std::size_t>(std::atol(argv[i + 1]));
  }
  const std::vector<ftimu::ImuSample> stream = make_stream(steps + 1);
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
  // Plain predict (gyro propagation of the sigma points).
  ftimu::AttitudeUkf ukf;
  ukf.reset(ftimu::AttitudeState{}, ftimu::AttitudeUkf::Cov::Identity() * 1e-4);
  ftimu::AttitudeUkf::Cov Q = ftimu::AttitudeUkf::Cov::Identity() * 1e-9;
  const double predict = median_ns_per_step(batches, steps, [&] {
    for (std::size_t i = 1; i <= steps; ++i) {
      const ftimu::Vec3 w = stream[i].gyro;
      ukf.predict(
          [&](const ftimu::AttitudeState& x) {
            ftimu::AttitudeState o;
            o.q = (x.q * ftimu::quat_exp((w - x.b) * 0.005)).normalized();
            o.b = x.b;
            return o;
          },
          Q);
      sink += ukf.state().q.w();
    }
  });
  std::printf("attitude UKF, median of %d batches of %zu steps:\n", batches, steps);
  std::printf("  full step (predict + innovation + update), accel + mag: %8.1f ns\n", full);
  std::printf("  full step, accel only:                                 %8.1f ns\n", accel_only);
  std::printf("  predict only:                                          %8.1f ns\n", predict);
  std::printf("(checksum %.3f)\n", sink);
  return 0;
}
