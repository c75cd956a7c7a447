// The warm restart's pure parts (issue 19, item 3): the state file's codec refuses what
// another build, a cut file or a flipped bit left; a filter resumed from a saved state
// goes on as the one it was taken from; and the file's round trip.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/protocol/warm_state.hpp"
#include "ftimu/io/daemon/warm_state_slots.hpp"
#include "ftimu/io/replay/simulated_set.hpp"
#include "ftimu/sim/flight.hpp"
#include "temp_dir.hpp"

using namespace ftimu;

namespace {

// Two seconds of a simulated flight through one filter: a state worth saving.
AttitudeFilter flown(sim::Flight& f, std::int64_t until_ns) {
  const Config config;
  AttitudeFilter filter(config.filter);
  sim::FlightStep step;
  while (f.next(step)) {
    if (!step.imu[0]) continue;
    filter.step(*step.imu[0]);
    if (step.imu[0]->t_ns >= until_ns) break;
  }
  return filter;
}

WarmState sample_state() {
  sim::Scenario s;
  s.seed = 3;
  s.imus = 1;
  sim::Flight f(s);
  const AttitudeFilter filter = flown(f, seconds_to_ns(2.0));
  WarmState w;
  w.saved_ns = 123'456'789;
  w.imu_count = 2;
  w.mode = 1;
  w.imu[0].filter_valid = true;
  w.imu[0].filter = filter.state();
  w.imu[1].align_valid = true;
  w.imu[1].align = PlainQuat::of(Quat(Eigen::AngleAxisd(0.03, Vec3::UnitX())));
  return w;
}

}  // namespace

TEST_CASE("warm state: what is encoded decodes the same", "[warm state]") {
  const WarmState w = sample_state();
  std::array<std::uint8_t, kWarmStateSize> b{};
  encode_warm_state(w, b);
  WarmStateError why = WarmStateError::kCrc;
  const auto back = decode_warm_state(b, &why);
  REQUIRE(back);
  CHECK(why == WarmStateError::kNone);
  CHECK(back->saved_ns == w.saved_ns);
  CHECK(back->imu_count == 2);
  CHECK(back->imu[0].filter_valid);
  CHECK_FALSE(back->imu[1].filter_valid);
  CHECK(back->imu[1].align_valid);
  CHECK(std::memcmp(&back->imu[0].filter, &w.imu[0].filter, sizeof(AttitudeFilterState)) == 0);
}

TEST_CASE("warm state: a cut, foreign, corrupted or absurd file is refused with its reason",
          "[warm state]") {
  const WarmState w = sample_state();
  std::array<std::uint8_t, kWarmStateSize> b{};
  encode_warm_state(w, b);
  WarmStateError why = WarmStateError::kNone;
  CHECK_FALSE(decode_warm_state(std::span<const std::uint8_t>(b.data(), b.size() - 1), &why));
  CHECK(why == WarmStateError::kSize);
  auto changed = [&](std::size_t at, std::uint8_t v) {
    std::array<std::uint8_t, kWarmStateSize> c = b;
    c[at] = v;
    return c;
  };
  CHECK_FALSE(decode_warm_state(changed(0, 'X'), &why));
  CHECK(why == WarmStateError::kMagic);
  CHECK_FALSE(decode_warm_state(changed(12, b[12] ^ 0x10), &why));  // another filter layout
  CHECK(why == WarmStateError::kLayout);
  CHECK_FALSE(
      decode_warm_state(changed(kWarmStateHeader + 40, b[kWarmStateHeader + 40] ^ 1), &why));
  CHECK(why == WarmStateError::kCrc);
  // A good CRC over a state no filter could have: a NaN attitude.
  WarmState bad = w;
  bad.imu[0].filter.ukf.x.q.v[3] = std::numeric_limits<double>::quiet_NaN();
  encode_warm_state(bad, b);
  CHECK_FALSE(decode_warm_state(b, &why));
  CHECK(why == WarmStateError::kInvalid);
  CHECK(std::string(to_string(why)).find("range") != std::string::npos);
}

TEST_CASE("a resumed filter goes on from the saved attitude and bias, not a levelling",
          "[warm state]") {
  // A 0.2 s gap in flight (a restart): resumed, the filter starts where the saved one
  // was, its bias and covariance kept, its tilt still shown; levelled instead on the
  // first sample after the gap, it takes the vehicle's acceleration for gravity.
  sim::Scenario s;
  s.seed = 21;
  s.imus = 1;
  s.profile.kind = sim::ProfileKind::aggressive;
  sim::Flight f(s);
  AttitudeFilter saved = flown(f, seconds_to_ns(20.0));
  REQUIRE(saved.estimate().aligned);
  const AttitudeFilter::State state = saved.state();
  sim::FlightStep after;
  bool more = false;
  while ((more = f.next(after)) &&
         (!after.imu[0] || after.imu[0]->t_ns < state.last_t_ns + seconds_to_ns(0.2))) {
  }
  REQUIRE(more);
  const Config config;
  AttitudeFilter resumed(config.filter);
  const std::int64_t t = after.imu[0]->t_ns - seconds_to_ns(0.005);
  REQUIRE(resumed.resume(state, t));
  CHECK(resumed.estimate().aligned);
  CHECK(resumed.estimate().t_ns == t);
  CHECK((resumed.estimate().bias - saved.estimate().bias).norm() == 0.0);
  CHECK(tilt_between(resumed.estimate().q, saved.estimate().q) == Approx(0.0).margin(1e-12));
  resumed.step(*after.imu[0]);
  CHECK(resumed.counters().initialisations == saved.counters().initialisations);  // no levelling
  CHECK(tilt_between(resumed.estimate().q, after.truth.q) < 0.1);  // what 0.2 s turned
  // Refused: a state later than the time asked, or one never initialised.
  AttitudeFilter other(config.filter);
  CHECK_FALSE(other.resume(state, state.last_t_ns - 1));
  CHECK_FALSE(other.initialized());
  CHECK_FALSE(other.resume(AttitudeFilter(config.filter).state(), t));
}

TEST_CASE("warm state file: written whole, read back, its absence is a cold start",
          "[warm state]") {
  test::TempDir dir;
  const std::string path = dir.file("state");
  const io::WarmStateRead none = io::read_warm_state_file(path);
  CHECK_FALSE(none.state);
  CHECK(none.problem.empty());
  const WarmState w = sample_state();
  CHECK(io::write_warm_state_file(path, w).empty());
  CHECK(dir.entries() == 1);  // no temporary left behind
  const io::WarmStateRead back = io::read_warm_state_file(path);
  REQUIRE(back.state);
  CHECK(back.state->saved_ns == w.saved_ns);
  dir.write("state", "garbage");
  const io::WarmStateRead bad = io::read_warm_state_file(path);
  CHECK_FALSE(bad.state);
  CHECK(bad.problem == path + ": not this build's size");
  const std::string e = io::write_warm_state_file(dir.file("missing/state"), w);
  CHECK(e.find("cannot write " + dir.file("missing/state") + ".tmp: No such file") == 0);
}

TEST_CASE("warm state path: configured, else systemd's runtime directory, else none",
          "[warm state]") {
  const char* was = std::getenv("RUNTIME_DIRECTORY");
  const std::string saved = was ? was : "";
  ::unsetenv("RUNTIME_DIRECTORY");
  CHECK(io::warm_state_path("").empty());
  CHECK(io::warm_state_path("/var/lib/x/state") == "/var/lib/x/state");
  ::setenv("RUNTIME_DIRECTORY", "/run/ftimud", 1);
  CHECK(io::warm_state_path("") == "/run/ftimud/state");
  ::setenv("RUNTIME_DIRECTORY", "/run/ftimud:/run/other", 1);
  CHECK(io::warm_state_path("") == "/run/ftimud/state");
  if (was)
    ::setenv("RUNTIME_DIRECTORY", saved.c_str(), 1);
  else
    ::unsetenv("RUNTIME_DIRECTORY");
}

TEST_CASE("warm state: the monitor's learning of three IMUs is saved and restored whole",
          "[warm state]") {
  sim::Scenario s;
  s.seed = 33;
  s.imus = 3;
  s.duration = 25.0;
  const Config config;
  std::array<std::uint8_t, FaultTolerantVoter::kLearningBytes> saved{};
  bool fits = false;
  io::SimulatedRun run;
  run.mode = VoteMode::kTriplexUkf;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState&) {
    if (!fits && ns_to_seconds(v.t_ns) >= 20.0) fits = voter.save_learning(saved);
  };
  io::run_simulated_set(s, config, run);
  REQUIRE(fits);
  FaultTolerantVoter fresh(3, VoteMode::kTriplexUkf, config.fdir);
  std::array<std::uint8_t, FaultTolerantVoter::kLearningBytes> blank{}, again{};
  REQUIRE(fresh.save_learning(blank));
  CHECK(blank != saved);  // 20 s of flight taught it something
  REQUIRE(fresh.restore_learning(saved));
  REQUIRE(fresh.save_learning(again));
  CHECK(again == saved);
  // A number no voter could have learned: refused, the voter left as it was.
  std::array<std::uint8_t, FaultTolerantVoter::kLearningBytes> bad = saved;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(bad.data() + 8, &nan, sizeof nan);
  FaultTolerantVoter other(3, VoteMode::kTriplexUkf, config.fdir);
  CHECK_FALSE(other.restore_learning(bad));
  REQUIRE(other.save_learning(again));
  std::size_t first_diff = 0;
  while (first_diff < again.size() && again[first_diff] == blank[first_diff]) ++first_diff;
  INFO("first difference at byte " << first_diff);
  CHECK(again == blank);
}
