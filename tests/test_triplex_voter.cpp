// Triplex: hardware voting flags the far reading with persistence; with UKF-backed
// isolation (triplex-ukf) a simultaneous double fault leaves the healthy IMU in
// charge, where hardware voting is outvoted.
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "voter_harness.hpp"

using namespace ftimu;
using ftimu::test::VoterHarness;

TEST_CASE("triplex: the far reading is flagged after the persistence time", "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplex);
  h.run(3.0);
  REQUIRE(h.log().empty());
  const double t0 = h.t();
  const VotedAttitude& v = h.run(0.2, [](VoterHarness& x) { x.frame(2).sample.accel.y() += 2.0; });
  const MonitorEvent* f = h.find_fault(Sensor::kAccel, 3);
  REQUIRE(f);
  CHECK(ns_to_seconds(f->t_ns) - t0 == Approx(0.05).margin(0.011));
  CHECK(v.faulty.bits() == 4);
  // Two healthy IMUs remain: the output is valid but redundancy is reduced.
  CHECK(v.status == OutputStatus::kDegraded);
  // A blip shorter than the persistence is not flagged.
  VoterHarness g(3, VoteMode::kTriplex);
  g.run(3.0);
  g.run(0.02, [](VoterHarness& x) { x.frame(0).sample.accel.y() += 2.0; });
  g.run(0.2);
  CHECK(g.find_fault(Sensor::kAccel, 1) == nullptr);
}

TEST_CASE("triplex: one IMU of three isolated reports degraded, as duplex does", "[triplex]") {
  for (VoteMode m : {VoteMode::kTriplex, VoteMode::kTriplexUkf}) {
    INFO(static_cast<int>(m));
    VoterHarness h(3, m);
    CHECK(h.run(3.0).status == OutputStatus::kOk);
    const VotedAttitude& v = h.run(0.5, [](VoterHarness& x) { x.frame(1).sample.gyro.z() += 0.5; });
    CHECK(v.faulty.bits() == 2);
    CHECK(v.status == OutputStatus::kDegraded);  // redundancy reduced: two of three left
    CHECK(v.source == OutputSource::kBlend);     // the output still comes from IMUs 1 and 3
    // Once the IMU is re-admitted the status is ok again.
    const VotedAttitude& w = h.run(5.0);
    CHECK(w.faulty.bits() == 0);
    CHECK(w.status == OutputStatus::kOk);
  }
}

TEST_CASE("triplex: an accelerometer fault leaves the gyro vote untouched", "[triplex]") {
  // Regression: the gyro offsets (b̂_0i differences) were learned over the IMUs
  // healthy in *every* automaton, so once IMU 3's accelerometer was isolated the
  // gyro offsets of IMUs 1-2 were re-learned against their own mean while IMU 3's
  // stayed frozen: the gyro vote (which still holds IMU 3's gyro) drifted apart
  // and the gyro automaton faulted an IMU whose gyro is healthy. Parts with
  // ZRO-tolerance biases (±0.25 rad/s apart) make the shift exceed the threshold.
  for (VoteMode m : {VoteMode::kTriplex, VoteMode::kTriplexUkf}) {
    INFO(static_cast<int>(m));
    VoterHarness h(3, m);
    const Vec3 bias[3] = {Vec3(0.25, 0.0, 0.0), Vec3(0.0, 0.0, 0.0), Vec3(-0.25, 0.0, 0.0)};
    auto biased = [&](VoterHarness& x) {
      for (int i = 0; i < 3; ++i) x.frame(i).sample.gyro += bias[i];
    };
    h.run(25.0, biased);  // offsets learned
    REQUIRE(h.log().empty());
    const VotedAttitude& v = h.run(45.0, [&](VoterHarness& x) {
      biased(x);
      x.frame(2).sample.accel.x() += 2.0;  // accelerometer fault on IMU 3
    });
    CHECK(h.find_fault(Sensor::kAccel, 3));
    for (const MonitorEvent& e : h.log()) CHECK(e.sensor != Sensor::kGyro);
    CHECK(v.automata[static_cast<int>(Sensor::kGyro)].state == MonitorState::kNormal);
    CHECK(v.faulty.bits() == 4);
  }
}

TEST_CASE("triplex: two IMUs failing alike outvote the healthy one", "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplex);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(1).sample.accel.x() += 2.0;
  });
  CHECK(v.faulty.bits() == 4);  // the healthy IMU 3 is the odd one out
}

TEST_CASE("triplex-ukf: a simultaneous double fault leaves the healthy IMU in charge",
          "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(1).sample.accel.x() += 2.0;
  });
  CHECK(v.faulty.bits() == 3);
  CHECK(v.source == OutputSource::kImu3);
  CHECK(v.status == OutputStatus::kDegraded);
}

TEST_CASE("triplex-ukf: two that agree outvote a third that its own filter does not explain",
          "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  // Every residual is off by 0.35 m/s² (beyond δ_A4: no IMU is quiet enough to vouch
  // alone, as on a vibrating airframe), IMU 1's by 1.5 more: IMUs 2 and 3 agree.
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
    for (int i = 0; i < 3; ++i) x.frame(i).sample.accel.x() += 0.35;
    x.frame(0).sample.accel.x() += 1.5;
  });
  CHECK(v.faulty.bits() == 1);
  const MonitorEvent* e = h.find_fault(Sensor::kAccel, 1);
  REQUIRE(e != nullptr);
  CHECK(h.find(Sensor::kAccel, MonitorState::kUndecidable) == nullptr);
}

TEST_CASE("triplex-ukf: Alert leaves the suspect IMU out of the blend", "[triplex]") {
  FdirConfig cfg;
  cfg.accel.fault_window = 1.0;  // hold the Alert long enough to look at it
  VoterHarness h(3, VoteMode::kTriplexUkf, cfg);
  h.run(3.0);
  // IMU 1's accelerometer moves and its filter is pulled 0.3 rad away: a blend of
  // all three would publish a third of that.
  const Quat pulled = quat_exp(Vec3(0.0, 0.0, 0.15));  // 0.3 rad
  const VotedAttitude& v = h.run(0.9, [&](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(0).estimate.q = pulled;
  });
  REQUIRE(v.automata[0].state == MonitorState::kAlert);
  CHECK(v.faulty.bits() == 0);
  CHECK(v.source == OutputSource::kBlend);  // IMUs 2 and 3
  // The output rests on two of three: "a fault is suspected" (docs/PROTOCOL.md).
  CHECK(v.suspected == ImuSet::of(0));
  CHECK(v.status == OutputStatus::kDegraded);
  CHECK(angle_between(v.q, Quat::Identity()) < 0.01);
}

TEST_CASE("triplex-ukf: a double fault still undecided leaves the consistent IMU in charge",
          "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  // IMUs 1 and 2 fail alike; IMU 3's own residual is off too (beyond δ_A3, so no IMU
  // vouches and the test is Undecidable), but by less than half as much.
  const VotedAttitude& v = h.run(0.5, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(1).sample.accel.x() += 2.0;
    x.frame(2).sample.accel.x() += 0.6;
  });
  REQUIRE(v.automata[0].state == MonitorState::kUndecidable);
  CHECK(v.faulty.bits() == 0);
  CHECK(v.status == OutputStatus::kDegraded);
  CHECK(v.source == OutputSource::kImu3);
}

TEST_CASE("triplex-ukf: the restart of an undecided test keeps the output on the consistent IMU",
          "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  const double t0 = h.t();
  // Two drifts at different rates; IMU 3 is off by a constant beyond δ_A3, so the test
  // is Undecidable until its restart (fdir.undecidable_retry) folds the constant into
  // the baselines. After it the faster drift passes δ_Z4 first: the slower one must
  // not come back into the output meanwhile.
  auto faults = [&](VoterHarness& x) {
    const double t = x.t() - t0;
    x.frame(0).sample.accel.x() += 2.0 + 4.0 * t;
    x.frame(1).sample.accel.x() += 2.0 + 1.0 * t;
    x.frame(2).sample.accel.x() += 0.6;
  };
  h.run(0.5, faults);
  REQUIRE(h.find(Sensor::kAccel, MonitorState::kUndecidable));
  const std::uint32_t resets = h.run(0.01, faults).reset_counter;
  const double retry = h.voter().config().undecidable_retry;
  bool always_imu3 = true;
  while (h.t() - t0 < retry + 1.0) {
    const VotedAttitude& v = h.run(0.005, faults);
    always_imu3 = always_imu3 && v.source == OutputSource::kImu3 && v.reset_counter == resets;
  }
  CHECK(always_imu3);
  CHECK(h.find_fault(Sensor::kAccel, 1));
}

TEST_CASE("triplex-ukf: double faults on different sensors", "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.5, [](VoterHarness& x) {
    x.frame(0).sample.gyro.y() += 0.5;
    x.frame(2).sample.mag.z() += 0.3 * 48.0;
  });
  CHECK(v.faulty.bits() == 5);
  CHECK(v.source == OutputSource::kImu2);
}

TEST_CASE("triplex: step allocates nothing", "[triplex][alloc]") {
  for (VoteMode m : {VoteMode::kTriplex, VoteMode::kTriplexUkf}) {
    VoterHarness h(3, m);
    h.run(3.0);
    const auto before = ftimu::test::allocation_count();
    for (int k = 0; k < 1000; ++k) {
      h.prepare();
      if (k > 300) h.frame(1).sample.accel.x() += 2.0;
      AlignedFrames set;
      set.t_ns = h.frame(0).sample.t_ns;
      for (int i = 0; i < 3; ++i) set.frame[static_cast<std::size_t>(i)] = &h.frame(i);
      h.voter().step(set);
    }
    CHECK(ftimu::test::allocation_count() == before);
  }
}
