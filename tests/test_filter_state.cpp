// The attitude filter's state taken out and restored (attitude_filter_state.hpp): a
// filter given a saved state steps on bit for bit as the one it was saved from, and a
// state that could not have come from a filter is refused without a trace.
#include <array>
#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "alloc_counter.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/sim/flight.hpp"

using namespace ftimu;

static_assert(std::is_trivially_copyable_v<AttitudeFilter::State>);

namespace {

std::size_t gap_at(std::size_t n) {
  return n * 17 / 20;
}

// One IMU of a simulated flight: standing still (zero-rate updates), take-off, the
// paper's manoeuvres, a magnetometer disturbed for longer than config()'s mag_relearn_after
// (rejected, then relearned), and a gap, a corrupted and a repeated sample.
std::vector<ImuSample> flight_samples() {
  sim::Scenario scenario;
  scenario.seed = 19;
  scenario.imus = 1;
  scenario.duration = 60.0;
  scenario.profile.kind = sim::ProfileKind::paper;
  sim::FaultSpec disturbed;
  disturbed.sensor = Sensor::kMag;
  disturbed.axis = sim::FaultAxis::all;
  disturbed.t_start = 2.0;
  disturbed.t_end = 45.0;
  disturbed.value = 0.6;
  scenario.faults = {disturbed};
  sim::Flight flight(scenario);
  std::vector<ImuSample> out;
  sim::FlightStep step;
  while (flight.next(step))
    if (step.imu[0]) out.push_back(*step.imu[0]);
  const std::size_t n = out.size();
  REQUIRE(n > 10000);
  for (std::size_t i = gap_at(n); i < n; ++i) out[i].t_ns += seconds_to_ns(0.5);
  out[n / 3].gyro.x() = std::numeric_limits<double>::quiet_NaN();
  out[2 * n / 3] = out[2 * n / 3 - 1];  // out of order
  return out;
}

// The defaults but for a field relearned after 5 s of rejection, so that the flight
// relearns it.
FilterConfig config() {
  FilterConfig c;
  c.mag_relearn_after = 5.0;
  return c;
}

const std::vector<ImuSample>& samples() {
  static const std::vector<ImuSample> s = flight_samples();
  return s;
}

bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

template <class A, class B>
bool same(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same(a(i), b(i))) return false;
  return true;
}

bool same(const AttitudeEstimate& a, const AttitudeEstimate& b) {
  return a.t_ns == b.t_ns && a.initialized == b.initialized && same(a.q.coeffs(), b.q.coeffs()) &&
         same(a.bias, b.bias) && same(a.rate, b.rate) &&
         same(a.accel_predicted, b.accel_predicted) && same(a.mag_predicted, b.mag_predicted) &&
         same(a.mag_reference, b.mag_reference) && same(a.accel_nis, b.accel_nis) &&
         same(a.heading_residual, b.heading_residual) && same(a.heading_nis, b.heading_nis) &&
         same(a.accel_noise_scale, b.accel_noise_scale) &&
         same(a.mag_noise_scale, b.mag_noise_scale) && a.mag_use == b.mag_use &&
         same(a.attitude_sigma, b.attitude_sigma) && a.at_rest == b.at_rest;
}

bool same(const AttitudeFilterCounters& a, const AttitudeFilterCounters& b) {
  return a.initialisations == b.initialisations && a.gaps == b.gaps &&
         a.out_of_order == b.out_of_order && a.bad_samples == b.bad_samples &&
         a.mag_rejected == b.mag_rejected && a.mag_relearned == b.mag_relearned &&
         a.accel_gated == b.accel_gated && a.rest_updates == b.rest_updates &&
         a.ukf.cholesky_repairs == b.ukf.cholesky_repairs &&
         a.ukf.covariance_resets == b.ukf.covariance_resets &&
         a.ukf.rejected_updates == b.ukf.rejected_updates;
}

// Steps both filters over samples [from, to); false at the first step they differ.
bool step_alike(AttitudeFilter& a, AttitudeFilter& b, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i) {
    a.step(samples()[i]);
    b.step(samples()[i]);
    if (!same(a.estimate(), b.estimate())) {
      UNSCOPED_INFO("estimates differ at sample " << i);
      return false;
    }
  }
  if (!same(a.counters(), b.counters())) return false;
  return same(a.state().ukf.covariance(), b.state().ukf.covariance());
}

// A state through bytes, as a file would carry it.
AttitudeFilter::State through_bytes(const AttitudeFilter::State& s) {
  std::array<unsigned char, sizeof s> bytes;
  std::memcpy(bytes.data(), static_cast<const void*>(&s), sizeof s);
  AttitudeFilter::State back;
  std::memcpy(static_cast<void*>(&back), bytes.data(), sizeof back);
  return back;
}

}  // namespace

TEST_CASE("a filter restored from a saved state steps on bit for bit", "[filter_state]") {
  const std::size_t n = samples().size();
  // On the ground, in the air, in the magnetic disturbance, around the bad samples.
  for (const std::size_t at : {n / 20, n / 4, n / 3, n / 2, 2 * n / 3, gap_at(n), n - 10}) {
    INFO("saved after sample " << at);
    AttitudeFilter original(config());
    for (std::size_t i = 0; i < at; ++i) original.step(samples()[i]);
    AttitudeFilter restored(config());
    REQUIRE(restored.set_state(through_bytes(original.state())));
    CHECK(same(restored.estimate(), original.estimate()));
    CHECK(same(restored.counters(), original.counters()));
    CHECK(step_alike(original, restored, at, n));
  }
  // The flight exercised what the state carries.
  AttitudeFilter whole(config());
  for (const ImuSample& s : samples()) whole.step(s);
  const AttitudeFilterCounters c = whole.counters();
  CHECK(c.rest_updates > 0);
  CHECK(c.mag_rejected > 0);
  CHECK(c.mag_relearned > 0);
  CHECK(c.gaps == 1);
  CHECK(c.bad_samples == 1);
  CHECK(c.out_of_order == 1);
}

TEST_CASE("a fresh filter's state is valid and restores a fresh filter", "[filter_state]") {
  AttitudeFilter fresh(config()), restored(config());
  REQUIRE(restored.set_state(fresh.state()));
  CHECK_FALSE(restored.initialized());
  CHECK(step_alike(fresh, restored, 0, 2000));
}

TEST_CASE("an invalid state is refused and changes nothing", "[filter_state]") {
  AttitudeFilter filter(config());
  const std::size_t at = samples().size() / 4;
  for (std::size_t i = 0; i < at; ++i) filter.step(samples()[i]);
  const AttitudeFilter::State good = filter.state();

  using Edit = void (*)(AttitudeFilter::State&);
  const std::vector<std::pair<const char*, Edit>> edits = {
      {"q not finite", [](AttitudeFilter::State& s) { s.ukf.x.q.v[0] = std::nan(""); }},
      {"q not unit", [](AttitudeFilter::State& s) { s.ukf.x.q.v[3] *= 1.01; }},
      {"q_g not unit", [](AttitudeFilter::State& s) { s.strapdown.v[1] += 0.1; }},
      {"bias infinite",
       [](AttitudeFilter::State& s) { s.ukf.x.b.v[2] = std::numeric_limits<double>::infinity(); }},
      {"P asymmetric", [](AttitudeFilter::State& s) { s.ukf.P.view()(0, 1) += 1e-6; }},
      {"P not positive", [](AttitudeFilter::State& s) { s.ukf.P.view()(4, 4) = -1e-6; }},
      {"P singular",
       [](AttitudeFilter::State& s) {
         s.ukf.P.view().row(2).setZero();
         s.ukf.P.view().col(2).setZero();
       }},
      {"fallback covariance not finite",
       [](AttitudeFilter::State& s) { s.ukf.reset_cov.view()(3, 3) = std::nan(""); }},
      {"gyro not finite", [](AttitudeFilter::State& s) { s.last_gyro.v[0] = std::nan(""); }},
      {"prefilter not finite",
       [](AttitudeFilter::State& s) { s.prefilter.lp2.v[1] = std::nan(""); }},
      {"prefilter weight beyond one", [](AttitudeFilter::State& s) { s.prefilter.weight2 = 1.5; }},
      {"prefilter spread negative", [](AttitudeFilter::State& s) { s.prefilter.spread = -1.0; }},
      {"prefilter lag memory not finite",
       [](AttitudeFilter::State& s) { s.prefilter.frame2.v[4] = std::nan(""); }},
      {"learned reference zero",
       [](AttitudeFilter::State& s) { s.mag_learned = true, s.mag_reference = PlainVec3{}; }},
      {"negative disturbance time", [](AttitudeFilter::State& s) { s.mag_disturbed_s = -1.0; }},
      {"published NIS not finite",
       [](AttitudeFilter::State& s) { s.published.accel_nis = std::nan(""); }},
      {"magnetometer use out of range",
       [](AttitudeFilter::State& s) { s.published.mag_use = static_cast<MagUse>(9); }},
      {"flag neither true nor false",
       [](AttitudeFilter::State& s) { std::memset(&s.at_rest, 2, sizeof s.at_rest); }},
      {"rest detector garbage",
       [](AttitudeFilter::State& s) {
         std::memset(static_cast<void*>(&s.rest), 0xff, sizeof s.rest);
       }},
  };
  REQUIRE(is_valid(good));
  for (const auto& [what, edit] : edits) {
    INFO(what);
    AttitudeFilter::State bad = good;
    edit(bad);
    CHECK_FALSE(is_valid(bad));
    AttitudeFilter refusing = filter, untouched = filter;
    CHECK_FALSE(refusing.set_state(bad));
    CHECK(same(refusing.estimate(), untouched.estimate()));
    CHECK(step_alike(refusing, untouched, at, at + 2000));
  }
}

TEST_CASE("restoring and stepping a restored filter allocate nothing", "[filter_state]") {
  AttitudeFilter original(config());
  const std::size_t at = samples().size() / 4;
  for (std::size_t i = 0; i < at; ++i) original.step(samples()[i]);
  AttitudeFilter restored(config());
  const std::uint64_t before = test::allocation_count();
  const AttitudeFilter::State saved = original.state();
  REQUIRE(restored.set_state(saved));
  for (std::size_t i = at; i < samples().size(); ++i) restored.step(samples()[i]);
  CHECK(test::allocation_count() - before == 0);
}
