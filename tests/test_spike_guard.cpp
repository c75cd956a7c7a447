#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"
#include "synthetic_imu.hpp"

using namespace ftimu;
using ftimu::test::StaticImu;

namespace {

constexpr double kDeg = 180.0 / kPi;

// The guard off: no change is ever beyond its threshold.
FilterConfig unguarded() {
  FilterConfig c;
  c.ingress.spike_angle = 1e9;
  return c;
}

// Runs a guarded and an unguarded filter and a clean reference over the same static
// IMU at 200 Hz; `corrupt` changes the gyro of the corrupted copy at sample k.
struct Trio {
  AttitudeFilter clean, guarded, unguarded_filter{unguarded()};
  int held = 0, spikes = 0;
  double worst_guarded = 0.0, worst_unguarded = 0.0;  // degrees from the clean filter
  template <class Corrupt>
  void run(int samples, Corrupt corrupt) {
    StaticImu imu;
    for (int k = 0; k < samples; ++k) {
      const ImuSample s = imu.sample(k);
      ImuSample bad = s;
      corrupt(k, bad.gyro);
      clean.step(s);
      const AttitudeEstimate& e = guarded.step(bad);
      held += e.gyro_held;
      spikes += e.gyro_spike;
      unguarded_filter.step(bad);
      worst_guarded = std::max(worst_guarded, angle_between(e.q, clean.estimate().q) * kDeg);
      worst_unguarded = std::max(
          worst_unguarded, angle_between(unguarded_filter.estimate().q, clean.estimate().q) * kDeg);
    }
  }
};

}  // namespace

TEST_CASE("spike guard: a one-sample gyro spike below the step bound moves nothing",
          "[spike_guard]") {
  // 5 rad/s for 5 ms would turn the attitude by 1.4°; the step bound (10 rad/s) lets it in.
  Trio t;
  t.run(2000, [](int k, Vec3& g) {
    if (k == 1000) g.y() += 5.0;
  });
  CHECK(t.held == 1);
  CHECK(t.spikes == 1);
  CHECK(t.guarded.counters().gyro_spikes == 1);
  CHECK(t.worst_guarded < 0.01);
  CHECK(t.worst_unguarded > 1.0);
}

TEST_CASE("spike guard: a spike two samples wide, of either sign, is dropped too",
          "[spike_guard]") {
  for (double second : {5.0, -5.0}) {
    Trio t;
    t.run(2000, [&](int k, Vec3& g) {
      if (k == 1000) g.x() += 5.0;
      if (k == 1001) g.x() += second;
    });
    INFO("second spike " << second);
    CHECK(t.spikes == 1);  // one decision, two samples
    CHECK(t.guarded.counters().gyro_spikes == 2);
    CHECK(t.worst_guarded < 0.01);
    CHECK(t.worst_unguarded > 1.0);
  }
}

TEST_CASE("spike guard: a change that stays is taken, and the filter ends where it would",
          "[spike_guard]") {
  // A step of 2 rad/s that stays: held for two samples (spike_max_samples), then stepped
  // as it read. From then on the guarded filter is the unguarded one, to the last digit.
  Trio t;
  t.run(1500, [](int k, Vec3& g) {
    if (k >= 1000) g.z() += 2.0;
  });
  CHECK(t.held == 2);
  CHECK(t.spikes == 0);
  CHECK(t.guarded.estimate().q.coeffs() == t.unguarded_filter.estimate().q.coeffs());
  CHECK(t.guarded.estimate().bias == t.unguarded_filter.estimate().bias);
}

TEST_CASE("spike guard: a run longer than spike_max_samples is taken as it read", "[spike_guard]") {
  // Three samples of alternating ±3 rad/s: beyond the two the guard holds, so they are
  // real to it, and the filter ends as the unguarded one.
  Trio t;
  t.run(1500, [](int k, Vec3& g) {
    if (k >= 1000 && k < 1003) g.x() += k % 2 ? 3.0 : -3.0;
  });
  CHECK(t.spikes == 0);
  CHECK(t.guarded.counters().gyro_spikes == 0);
  CHECK(t.guarded.estimate().q.coeffs() == t.unguarded_filter.estimate().q.coeffs());
}

TEST_CASE("spike guard: on a vibrating IMU the threshold follows the learned change",
          "[spike_guard]") {
  // White gyro noise of 0.2 rad/s at 120 Hz (a quadrotor's Xsens DOT): its sample-to-sample
  // change (largest axis) has a mean of ≈ 0.39 rad/s; six σ of it ≈ 2.9 rad/s, far above the
  // 0.2° term (0.42 rad/s at 120 Hz). Almost nothing of the vibration is held.
  StaticImu imu;
  imu.rate_hz = 120.0;
  imu.gyro_sigma = 0.2;
  AttitudeFilter f;
  int held = 0;
  const int n = 120 * 60;
  for (int k = 0; k < n; ++k) held += f.step(imu.sample(k)).gyro_held;
  const SpikeGuardState& g = f.state().spike;
  CHECK(g.mean_change == Approx(0.39).epsilon(0.1));
  CHECK(spike_threshold(f.config().ingress, g, 1.0 / 120.0) > 2.0);
  CHECK(held < n / 1000);
  // On the quiet IMU the 0.2° term rules.
  CHECK(spike_threshold(f.config().ingress, SpikeGuardState{}, 1.0 / 200.0) ==
        Approx(0.0035 * 200.0));
}

TEST_CASE("spike guard: a held sample is shown to the fault monitor as the reading used",
          "[spike_guard]") {
  StaticImu imu;
  AttitudeFilter filter;
  SampleGate gate;
  ImuFrame frame;
  for (int k = 0; k < 400; ++k) {
    ImuSample s = imu.sample(k);
    const Vec3 before = filter.state().last_gyro.view();
    if (k == 300) s.gyro.y() += 5.0;
    REQUIRE(step_frame(gate, filter, s, frame));
    if (k == 300) {
      CHECK(frame.estimate.gyro_held);
      CHECK(frame.sample.gyro == before);
    }
    if (k == 301) CHECK(frame.estimate.gyro_spike);
  }
}

TEST_CASE("spike guard: what it learned is part of the saved state", "[spike_guard]") {
  StaticImu imu;
  imu.gyro_sigma = 0.1;
  AttitudeFilter a;
  for (int k = 0; k < 1000; ++k) a.step(imu.sample(k));
  AttitudeFilter b;
  REQUIRE(b.set_state(a.state()));
  CHECK(b.state().spike.mean_change == a.state().spike.mean_change);
  CHECK(b.state().spike.mean_change > 0.05);
  AttitudeFilterState bad = a.state();
  bad.spike.mean_change = -1.0;
  CHECK_FALSE(is_valid(bad));
  bad.spike.mean_change = std::nan("");
  CHECK_FALSE(is_valid(bad));
}

TEST_CASE("spike guard: a reload that shortens the run ends a longer hold at once",
          "[spike_guard]") {
  // Held two samples with spike_max_samples 4, then reloaded to 1: the next sample that
  // is not back ends the hold (taken as read), and the filter is the unguarded one.
  FilterConfig c;
  c.ingress.spike_max_samples = 4;
  AttitudeFilter guarded(c), plain(unguarded());
  StaticImu imu;
  for (int k = 0; k < 1100; ++k) {
    ImuSample s = imu.sample(k);
    if (k >= 1000) s.gyro.z() += 2.0;
    if (k == 1002) {
      c.ingress.spike_max_samples = 1;
      guarded.set_config(c);
    }
    guarded.step(s);
    plain.step(s);
  }
  CHECK(guarded.counters().gyro_spikes == 0);
  CHECK(guarded.estimate().q.coeffs() == plain.estimate().q.coeffs());
}
