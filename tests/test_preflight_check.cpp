// The preflight consistency check (preflight_check.hpp, voter_preflight.cpp; issue 18,
// item 5): at rest, a part beyond its type's tolerance is a fault, or, where nothing
// tells which part of two is wrong, the automaton is Undecidable; never learned away as
// an offset. Unit cases on the check alone, then simulated ground starts (5 s standing,
// docs/SIMULATOR.md) through the filters, pairer and voter as the replay runs them.
#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/preflight_check.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;
using detail::PreflightCheck;

namespace {

constexpr double kG = 9.80665;
const Vec3 kGravity(0.0, 0.0, -kG);
const Vec3 kField(24.0, 0.0, 41.569);  // µT, 48 µT at 60° dip

// `seconds` at 200 Hz of IMU readings `accel`, `gyro`, `mag` (the same for every IMU
// unless edited by `edit(i, accel, gyro, mag)`), into `check`.
template <class Edit>
void stand(PreflightCheck& check, int imus, double seconds, Edit edit,
           const PreflightConfig& cfg = {}) {
  static std::int64_t t_ns = 0;
  for (int k = 0; k < static_cast<int>(seconds * 200.0); ++k) {
    t_ns += 5'000'000;
    for (int i = 0; i < imus; ++i) {
      // A little deterministic noise, as a live part reads.
      const double n = 0.01 * std::sin(0.7 * k + i);
      Vec3 a = kGravity + Vec3(n, -n, n), w(n * 0.1, n * 0.1, -n * 0.1), m = kField;
      edit(i, a, w, m);
      check.add(i, t_ns, a, w, &m, cfg);
    }
  }
}
void stand(PreflightCheck& check, int imus, double seconds) {
  stand(check, imus, seconds, [](int, Vec3&, Vec3&, Vec3&) {});
}

// The verdict on `s` over IMUs 0..imus-1, every one a candidate.
detail::PreflightVerdict verdict(const PreflightCheck& check, Sensor s, int imus,
                                 const PreflightConfig& cfg = {}) {
  return check.judge(s, ImuSet::first(imus), ImuSet::first(imus), kG, cfg);
}

}  // namespace

TEST_CASE("preflight: healthy parts of a type at rest pass, at their datasheet tolerances",
          "[preflight]") {
  PreflightCheck check;
  // Two uncalibrated parts 60 mg apart on x and 1° apart in mounting, the gyro at its
  // MPU-9250 turn-on tolerance (5°/s), the magnetometers' hard irons 20° apart.
  stand(check, 2, 2.0, [](int i, Vec3& a, Vec3& w, Vec3& m) {
    if (i != 1) return;
    a += Vec3(0.59, 0.0, 0.0) + Vec3(0.0, 0.17, 0.0);
    w += Vec3(0.087, 0.0, 0.0);
    m = Eigen::AngleAxisd(0.35, Vec3::UnitY()) * m;
  });
  for (Sensor s : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag}) {
    const auto v = verdict(check, s, 2);
    CHECK(!v.any());
    CHECK(v.judged == ImuSet::first(2));
    CHECK(v.worst < 1.0);
  }
}

TEST_CASE("preflight: nothing is judged before the configured rest", "[preflight]") {
  PreflightCheck check;
  stand(check, 2, 0.5, [](int i, Vec3& a, Vec3&, Vec3&) {
    if (i == 1) a.z() += 5.0;
  });
  CHECK(!verdict(check, Sensor::kAccel, 2).any());
  stand(check, 2, 0.6, [](int i, Vec3& a, Vec3&, Vec3&) {
    if (i == 1) a.z() += 5.0;
  });
  CHECK(verdict(check, Sensor::kAccel, 2).blamed == ImuSet::of(1));
}

TEST_CASE("preflight: an accelerometer whose norm is not gravity is blamed on its own",
          "[preflight]") {
  PreflightCheck check;
  stand(check, 2, 1.5, [](int i, Vec3& a, Vec3&, Vec3&) {
    if (i == 1) a.z() -= 2.0;  // reads 11.8 m/s^2 at rest
  });
  const auto v = verdict(check, Sensor::kAccel, 2);
  CHECK(v.blamed == ImuSet::of(1));
  CHECK(v.undecided.empty());
  CHECK(v.worst == Approx(2.0 / 1.5).epsilon(0.02));
  CHECK(!verdict(check, Sensor::kGyro, 2).any());
  CHECK(!verdict(check, Sensor::kMag, 2).any());
}

TEST_CASE(
    "preflight: two accelerometers parted along the horizontal are undecided, three name "
    "the odd one",
    "[preflight]") {
  const auto off = [](int i, Vec3& a, Vec3&, Vec3&) {
    if (i == 1) a.x() += 2.9;  // 0.3 g across gravity: its norm moves 0.4 m/s^2 only
  };
  PreflightCheck two;
  stand(two, 2, 1.5, off);
  const auto v2 = verdict(two, Sensor::kAccel, 2);
  CHECK(v2.blamed.empty());
  CHECK(v2.undecided == ImuSet::first(2));
  PreflightCheck three;
  stand(three, 3, 1.5, off);
  const auto v3 = verdict(three, Sensor::kAccel, 3);
  CHECK(v3.blamed == ImuSet::of(1));
  CHECK(v3.undecided.empty());
  // Once it is isolated, the two left are compared and agree: it stays blamed, they do not.
  const auto out = three.judge(Sensor::kAccel, ImuSet::first(3), ImuSet::from_bits(0b101), kG, {});
  CHECK(out.blamed.empty());
  CHECK(out.undecided.empty());
}

TEST_CASE("preflight: a gyro reading beyond any part's turn-on bias is blamed on its own",
          "[preflight]") {
  PreflightCheck check;
  stand(check, 3, 1.5, [](int i, Vec3&, Vec3& w, Vec3&) {
    if (i == 2) w.y() += 0.5;
  });
  CHECK(verdict(check, Sensor::kGyro, 3).blamed == ImuSet::of(2));
  CHECK(!verdict(check, Sensor::kAccel, 3).any());
  // Blamed on its own: also while it is out of the comparison (no re-admission so).
  CHECK(check.judge(Sensor::kGyro, ImuSet::first(3), ImuSet::first(2), kG, {}).blamed ==
        ImuSet::of(2));
}

TEST_CASE("preflight: magnetometers are compared by direction, not by norm", "[preflight]") {
  PreflightCheck check;
  // IMU 1 reads in gauss, IMU 2 in µT, IMU 3 upside down (its field 120° off at 60° dip).
  stand(check, 3, 1.5, [](int i, Vec3&, Vec3&, Vec3& m) {
    if (i == 0) m *= 0.01;
    if (i == 2) m = Eigen::AngleAxisd(M_PI, Vec3::UnitX()) * m;
  });
  CHECK(verdict(check, Sensor::kMag, 3).blamed == ImuSet::of(2));
  PreflightCheck pair;
  stand(pair, 2, 1.5, [](int i, Vec3&, Vec3&, Vec3& m) {
    if (i == 1) m = Eigen::AngleAxisd(M_PI, Vec3::UnitX()) * m;
  });
  CHECK(verdict(pair, Sensor::kMag, 2).undecided == ImuSet::first(2));
}

TEST_CASE("preflight: a bound of 0 checks nothing, and a move starts the means again",
          "[preflight]") {
  PreflightConfig off;
  off.accel = 0.0;
  off.gyro = 0.0;
  off.mag_angle = 0.0;
  const auto broken = [](int i, Vec3& a, Vec3& w, Vec3& m) {
    if (i == 1) a.z() -= 3.0, w.x() += 1.0, m = -m;
  };
  PreflightCheck check;
  stand(check, 2, 1.5, broken, off);
  for (Sensor s : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag})
    CHECK(!verdict(check, s, 2, off).any());
  CHECK(verdict(check, Sensor::kAccel, 2).any());
  check.restart();
  CHECK(check.rest(1) == 0.0);
  CHECK(!verdict(check, Sensor::kAccel, 2).any());
}

TEST_CASE(
    "preflight: after a long rest the means follow a part that comes right within a "
    "window",
    "[preflight]") {
  PreflightCheck check;
  stand(check, 2, 30.0, [](int i, Vec3& a, Vec3&, Vec3&) {
    if (i == 1) a.z() -= 2.0;
  });
  CHECK(verdict(check, Sensor::kAccel, 2).blamed == ImuSet::of(1));
  stand(check, 2, 5.0);  // lifted from the steel table: 5 windows later
  CHECK(!verdict(check, Sensor::kAccel, 2).any());
}

// ---- Simulated ground starts through the whole core ----

namespace {

struct GroundStart {
  std::vector<MonitorEvent> events;
  std::optional<double> first_preflight_s;  // first transition the check caused
  double automata_start_s = -1.0;           // the first set after the start-up window
  bool degraded_at_rest = true;  // every output at rest from the check's first event: degraded
  VotedAttitude last;
  double tilt_max_flying = 0.0;   // rad, output against the truth after take-off
  double angle_max_flying = 0.0;  // rad, the same for the whole attitude
};

// `check`: false sets every bound of fdir.preflight to 0 (not checked), as before it.
GroundStart ground_start(const std::vector<std::string>& faults, VoteMode mode, int imus,
                         std::uint64_t seed = 4242, bool check = true) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = imus;
  s.duration = 30.0;
  for (const std::string& f : faults) s.faults.push_back(sim::parse_fault(f));
  const double ground = s.profile.ground_time >= 0.0
                            ? s.profile.ground_time
                            : sim::profile_default_ground_time(s.profile.kind);
  Config config;
  if (!check) {
    config.fdir.preflight.accel = 0.0;
    config.fdir.preflight.gyro = 0.0;
    config.fdir.preflight.mag_angle = 0.0;
  }
  GroundStart r;
  io::SimulatedRun run;
  run.mode = mode;
  std::optional<double> first_set;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState& truth) {
    const double t = ns_to_seconds(v.t_ns);
    if (!first_set && v.status != OutputStatus::kNoValidOutput) first_set = t;
    for (const MonitorEvent& e : voter.events()) {
      r.events.push_back(e);
      if (e.cause == EventCause::kPreflight && !r.first_preflight_s) r.first_preflight_s = t;
    }
    if (first_set && r.automata_start_s < 0.0 && t >= *first_set + config.fdir.startup_time)
      r.automata_start_s = t;
    if (r.first_preflight_s && t < ground - 0.5)
      r.degraded_at_rest = r.degraded_at_rest && v.status == OutputStatus::kDegraded;
    if (t > ground + 2.0) {
      r.tilt_max_flying = std::max(r.tilt_max_flying, tilt_between(v.q, truth.q));
      r.angle_max_flying = std::max(r.angle_max_flying, angle_between(v.q, truth.q));
    }
    r.last = v;
  };
  io::run_simulated_set(s, config, run);
  return r;
}

}  // namespace

TEST_CASE(
    "preflight: a part wrong from power-on is isolated within 1 s of the automata "
    "starting, and stays out",
    "[preflight][flight]") {
  // Before the check each of these was learned away as the part's static difference
  // during start-up: no event in the whole flight.
  for (const std::string& fault :
       {std::string("imu=2,sensor=accel,axis=z,type=bias,t=0,value=0.3"),
        std::string("imu=2,sensor=gyro,axis=x,type=bias,t=0,value=0.5")}) {
    CAPTURE(fault);
    const GroundStart r = ground_start({fault}, VoteMode::kDuplex, 2);
    REQUIRE(r.first_preflight_s.has_value());
    CHECK(*r.first_preflight_s - r.automata_start_s <= 1.0);
    const bool gyro = fault.find("gyro") != std::string::npos;
    const auto& a =
        r.last.automata[static_cast<std::size_t>(gyro ? Sensor::kGyro : Sensor::kAccel)];
    CHECK(a.state == MonitorState::kFault);
    CHECK(a.faulty == ImuSet::of(1));
    CHECK(r.last.faulty == ImuSet::of(1));
    CHECK(r.degraded_at_rest);
    CHECK(r.tilt_max_flying < 0.1);
    for (const MonitorEvent& e : r.events) CHECK(e.imu != 1);  // the healthy IMU never named
    // Without the check: learned away, silent all flight.
    CHECK(ground_start({fault}, VoteMode::kDuplex, 2, 4242, false).events.empty());
  }
}

TEST_CASE(
    "preflight: two accelerometers parted across gravity from power-on leave a pair "
    "Undecidable at rest, and nobody isolated on the guess",
    "[preflight][flight]") {
  // Which of the two is wrong nothing tells (each filter levelled on its own part): the
  // pair is reported and degraded while the vehicle stands; in flight it goes on as
  // before the check, never isolating the healthy part on a test that cannot tell.
  const GroundStart r =
      ground_start({"imu=2,sensor=accel,axis=x,type=bias,t=0,value=0.3"}, VoteMode::kDuplex, 2);
  REQUIRE(r.first_preflight_s.has_value());
  CHECK(*r.first_preflight_s - r.automata_start_s <= 1.0);
  CHECK(r.degraded_at_rest);
  bool undecidable = false;
  for (const MonitorEvent& e : r.events) {
    CHECK(e.imu != 1);
    if (e.sensor != Sensor::kAccel || e.to != MonitorState::kUndecidable) continue;
    undecidable = true;
    CHECK(e.cause == EventCause::kPreflight);
  }
  CHECK(undecidable);
  // Three IMUs: the two that agree name the third at once.
  const GroundStart t =
      ground_start({"imu=2,sensor=accel,axis=x,type=bias,t=0,value=0.3"}, VoteMode::kTriplexUkf, 3);
  REQUIRE(t.first_preflight_s.has_value());
  CHECK(*t.first_preflight_s - t.automata_start_s <= 1.0);
  CHECK(t.last.automata[static_cast<std::size_t>(Sensor::kAccel)].faulty == ImuSet::of(1));
  CHECK(t.last.faulty == ImuSet::of(1));
}

TEST_CASE("preflight: a magnetometer far off from power-on is named by the two that agree",
          "[preflight][flight]") {
  const GroundStart t = ground_start({"imu=3,sensor=mag,axis=all,type=bias,t=0,value=-2.0"},
                                     VoteMode::kTriplexUkf, 3);
  REQUIRE(t.first_preflight_s.has_value());
  CHECK(*t.first_preflight_s - t.automata_start_s <= 1.0);
  CHECK(t.last.automata[static_cast<std::size_t>(Sensor::kMag)].faulty == ImuSet::of(2));
  // The blend the filters were aligned to in start-up held the part's heading, 130° off:
  // realigned on the two and its filter restarted, the output is the healthy heading
  // (0.77 rad off all flight before, with the part isolated).
  CHECK(t.angle_max_flying < 0.15);
  CHECK(t.last.status == OutputStatus::kDegraded);
}

TEST_CASE("preflight: healthy ground starts raise nothing", "[preflight][flight]") {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    CAPTURE(seed);
    const GroundStart d = ground_start({}, VoteMode::kDuplex, 2, seed);
    CHECK(!d.first_preflight_s.has_value());
    CHECK(d.events.empty());
    const GroundStart t = ground_start({}, VoteMode::kTriplexUkf, 3, seed);
    CHECK(!t.first_preflight_s.has_value());
    CHECK(t.events.empty());
  }
}
