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
  const MonitorEvent* f = h.find(Sensor::kAccel, MonitorState::kFaultImu3);
  REQUIRE(f);
  CHECK(ns_to_seconds(f->t_ns) - t0 == Approx(0.05).margin(0.011));
  CHECK(v.faulty_mask == 4);
  // Two healthy IMUs remain: the output is valid but redundancy is reduced.
  CHECK(v.status == OutputStatus::kDegraded);
  // A blip shorter than the persistence is not flagged.
  VoterHarness g(3, VoteMode::kTriplex);
  g.run(3.0);
  g.run(0.02, [](VoterHarness& x) { x.frame(0).sample.accel.y() += 2.0; });
  g.run(0.2);
  CHECK(g.find(Sensor::kAccel, MonitorState::kFaultImu1) == nullptr);
}

TEST_CASE("triplex: one IMU of three isolated reports degraded, as duplex does", "[triplex]") {
  for (VoteMode m : {VoteMode::kTriplex, VoteMode::kTriplexUkf}) {
    INFO(static_cast<int>(m));
    VoterHarness h(3, m);
    CHECK(h.run(3.0).status == OutputStatus::kOk);
    const VotedAttitude& v = h.run(0.5, [](VoterHarness& x) { x.frame(1).sample.gyro.z() += 0.5; });
    CHECK(v.faulty_mask == 2);
    CHECK(v.status == OutputStatus::kDegraded);  // redundancy reduced: two of three left
    CHECK(v.source == OutputSource::kBlend);     // the output still comes from IMUs 1 and 3
    // Once the IMU is re-admitted the status is ok again.
    const VotedAttitude& w = h.run(5.0);
    CHECK(w.faulty_mask == 0);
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
    CHECK(h.find(Sensor::kAccel, MonitorState::kFaultImu3));
    for (const MonitorEvent& e : h.log()) CHECK(e.sensor != Sensor::kGyro);
    CHECK(v.states[static_cast<int>(Sensor::kGyro)] == MonitorState::kNormal);
    CHECK(v.faulty_mask == 4);
  }
}

TEST_CASE("triplex: two IMUs failing alike outvote the healthy one", "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplex);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(1).sample.accel.x() += 2.0;
  });
  CHECK(v.faulty_mask == 4);  // the healthy IMU 3 is the odd one out
}

TEST_CASE("triplex-ukf: a simultaneous double fault leaves the healthy IMU in charge",
          "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;
    x.frame(1).sample.accel.x() += 2.0;
  });
  CHECK(v.faulty_mask == 3);
  CHECK(v.source == OutputSource::kImu3);
  CHECK(v.status == OutputStatus::kDegraded);
}

TEST_CASE("triplex-ukf: double faults on different sensors", "[triplex]") {
  VoterHarness h(3, VoteMode::kTriplexUkf);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.5, [](VoterHarness& x) {
    x.frame(0).sample.gyro.y() += 0.5;
    x.frame(2).sample.mag.z() += 0.3 * 48.0;
  });
  CHECK(v.faulty_mask == 5);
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
