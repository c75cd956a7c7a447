// The duplex voter's output: what is published in Normal, Alert and Fault, the
// bumpless switch, the PX4-style reset counter, the degraded states, and that a
// step allocates nothing.
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "voter_harness.hpp"

using namespace ftimu;
using ftimu::test::VoterHarness;

namespace {
const Quat kPlus = quat_exp(Vec3(0.02, 0.0, 0.0));    // IMU 1's filter: +0.02 rad roll
const Quat kMinus = quat_exp(Vec3(-0.02, 0.0, 0.0));  // IMU 2's filter: −0.02 rad roll
void apart(VoterHarness& h) {
  h.frame(0).estimate.q = kPlus;
  h.frame(1).estimate.q = kMinus;
}
}  // namespace

TEST_CASE("duplex: Normal publishes the mean of the two filters", "[duplex]") {
  VoterHarness h(2, VoteMode::kDuplex);
  const VotedAttitude& v = h.run(3.0, apart);
  CHECK(v.status == OutputStatus::kOk);
  CHECK(v.source == OutputSource::kBlend);
  CHECK(angle_between(v.q, Quat::Identity()) < 1e-6);
  CHECK(v.faulty.bits() == 0);
}

TEST_CASE("duplex: a switch of source is bumpless and keeps the blend's frame", "[duplex]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(12.0, apart);  // long enough to learn each filter's rotation to the blend
  Quat prev = h.step().q;
  double max_step = 0.0;
  const VotedAttitude* v = nullptr;
  for (int k = 0; k < 400; ++k) {
    h.prepare();
    apart(h);
    h.frame(0).sample.accel.x() += 2.0;  // IMU 1 faults
    v = &h.step();
    max_step = std::max(max_step, angle_between(prev, v->q));
    prev = v->q;
  }
  REQUIRE(v->faulty.bits() == 1);
  CHECK(v->source == OutputSource::kImu2);
  CHECK(v->status == OutputStatus::kDegraded);  // redundancy lost
  CHECK(max_step < 1e-3);                       // no step at the switch
  CHECK(v->reset_counter == 0);
  // IMU 2 mapped by its learned rotation lands where the blend was.
  CHECK(angle_between(v->q, Quat::Identity()) < 2e-3);
}

TEST_CASE("duplex: a step beyond max_step is published as a reset", "[duplex]") {
  FdirConfig cfg;
  cfg.output.max_step = 0.1;
  VoterHarness h(2, VoteMode::kDuplex, cfg);
  h.run(3.0);
  const Quat before = h.step().q;
  // IMU 1 restarts its filter far away, then IMU 2 loses its link: the source
  // becomes IMU 1 alone and its attitude is 0.5 rad from the published one.
  const Quat far = quat_exp(Vec3(0.0, 0.0, 0.5));
  const VotedAttitude& v = h.run(0.3, [&](VoterHarness& x) {
    x.frame(0).estimate.q = far;
    x.frame(0).filter_resets = 1;
    x.drop(1);
  });
  CHECK(v.reset_counter >= 1);
  CHECK(v.source == OutputSource::kImu1);
  CHECK(angle_between(v.q, far) < 1e-3);  // no large offset carried: stepped
  CHECK(angle_between(v.delta_q_reset, Quat::Identity()) > 0.1);
  CHECK(angle_between(before, v.q) > 0.4);
}

TEST_CASE("duplex: both IMUs faulted -> no valid output, reported", "[duplex]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  const Vec3 held = h.frame(1).sample.gyro;
  const VotedAttitude& v = h.run(0.5, [&](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 2.0;  // accelerometer of IMU 1
    x.frame(1).sample.gyro = held;       // frozen gyro of IMU 2
  });
  CHECK(v.faulty.bits() == 3);
  CHECK(v.status == OutputStatus::kNoValidOutput);
  CHECK(v.source == OutputSource::kNone);
}

TEST_CASE("duplex: magnetometers frozen alike stay Undecidable, without an event flood",
          "[duplex]") {
  // Found by a replay of two logs whose magnetometer columns were held constant: the
  // IMUs agree, so the alert cleared, and the next sample's exact repeats raised it
  // again, four events per sample.
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  // Both from the same sample (one of them earlier would be isolated first, alone).
  const Vec3 held = VoterHarness::field() + Vec3(0.3, 0.0, 0.0);
  const std::size_t before = h.log().size();
  const VotedAttitude& v = h.run(3.0, [&](VoterHarness& x) {
    x.frame(0).sample.mag = held;
    x.frame(1).sample.mag = held;
  });
  CHECK(v.automata[2].state == MonitorState::kUndecidable);
  CHECK(v.status == OutputStatus::kDegraded);
  CHECK(v.faulty.bits() == 0);
  CHECK(h.log().size() - before == 2);  // Normal → Alert → Undecidable, once
  // Live again: back to Normal once they agree for the clear window.
  const VotedAttitude& w = h.run(1.0);
  CHECK(w.automata[2].state == MonitorState::kNormal);
}

TEST_CASE("duplex: Alert leans on the IMU whose own filter stays consistent", "[duplex]") {
  FdirConfig cfg;
  cfg.accel.fault_window = 1.0;  // hold the Alert long enough to look at it
  VoterHarness h(2, VoteMode::kDuplex, cfg);
  h.run(3.0);
  const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) { x.frame(1).sample.accel.z() += 2.0; });
  REQUIRE(v.automata[0].state == MonitorState::kAlert);
  CHECK(v.source == OutputSource::kImu1);
  CHECK(v.faulty.bits() == 0);
}

TEST_CASE("single: pass-through of the one filter plus its link automaton", "[duplex]") {
  VoterHarness h(1, VoteMode::kSingle);
  const VotedAttitude& v = h.run(1.0, [](VoterHarness& x) { x.frame(0).estimate.q = kPlus; });
  CHECK(v.source == OutputSource::kImu1);
  CHECK(v.status == OutputStatus::kOk);
  CHECK(angle_between(v.q, kPlus) < 1e-9);
  const VotedAttitude& w = h.run(0.2, [](VoterHarness& x) { x.drop(0); });
  CHECK(w.status == OutputStatus::kNoValidOutput);
  CHECK(w.faulty.bits() == 1);
}

TEST_CASE("duplex: step allocates nothing", "[duplex][alloc]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  std::size_t events = 0;
  const auto before = ftimu::test::allocation_count();
  for (int k = 0; k < 2000; ++k) {
    h.prepare();
    if (k > 500) h.frame(0).sample.accel.x() += 2.0;
    if (k % 50 == 0) h.drop(1);
    AlignedFrames set;
    set.t_ns = h.frame(0).sample.t_ns;
    set.frame[0] = &h.frame(0);
    set.frame[1] = k % 50 == 0 ? nullptr : &h.frame(1);
    set.missed[1] = k % 50 == 0 ? 1 : 0;
    h.voter().step(set);
    events += h.voter().events().size();
  }
  CHECK(ftimu::test::allocation_count() == before);
  CHECK(events > 0);
}

// Both links stalled for 2 s (the voter gets no set), both filters re-initialised
// meanwhile on a vehicle that turned by 3.84°. The offset from the held attitude is
// not a switch between two current sources and must not be carried (nor vanish in
// one 2 s decay step): the output steps once, counted, with q_after = Δq ⊗ q_before.
TEST_CASE("duplex: after both IMUs were lost, the re-initialised output is a counted reset",
          "[duplex]") {
  const bool initialising = GENERATE(false, true);  // the filters' first frames uninitialised
  CAPTURE(initialising);
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  VotedAttitude prev = h.step();
  for (int k = 0; k < 400; ++k) h.prepare();  // 2 s without a set
  const Quat turned = quat_exp(Vec3(0.0, 0.0, 3.84 * kPi / 180.0));
  int resets = 0;
  for (int k = 0; k < 200; ++k) {
    h.prepare();
    for (int i = 0; i < 2; ++i) {
      h.frame(i).filter_resets = 1;
      h.frame(i).estimate.q = turned;
      h.frame(i).estimate.initialized = !initialising || k >= 10;
    }
    const VotedAttitude v = h.step();
    if (v.reset_counter != prev.reset_counter) {
      ++resets;
      CHECK(angle_between(v.q, (v.delta_q_reset * prev.q).normalized()) < 1e-9);
    } else {
      // The filters do not move: without a reset only the bumpless decay may.
      CHECK(angle_between(v.q, prev.q) < 0.01);
    }
    prev = v;
  }
  CHECK(resets == 1);
  CHECK(angle_between(prev.q, turned) < 1e-6);
  CHECK(prev.status == OutputStatus::kOk);
}

// The pairer refused the healthy IMU's frame (late after a host stall), so its set
// holds only the isolated IMU's, or no frame at all: a missed sample is a link Alert
// (docs/FDIR.md), not a lost IMU. Until link.timeout the output goes on from the
// healthy IMU's last estimate; past it, "no valid output".
TEST_CASE("duplex: a set without the healthy IMU's frame holds the output until link.timeout",
          "[duplex]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  auto imu2_faulty = [](VoterHarness& x) { x.frame(1).sample.accel.x() += 2.0; };
  const VotedAttitude& isolated = h.run(2.0, imu2_faulty);
  REQUIRE(isolated.faulty.bits() == 2);
  REQUIRE(isolated.source == OutputSource::kImu1);
  const bool empty = GENERATE(false, true);  // IMU 2's frame in the set, or none at all
  CAPTURE(empty);
  const Quat before = isolated.q;
  const std::uint32_t resets = isolated.reset_counter;
  // 45 ms without IMU 1: below the default link.timeout of 50 ms.
  for (int k = 0; k < 9; ++k) {
    h.prepare();
    imu2_faulty(h);
    h.drop(0);
    if (empty) h.drop(1);
    const VotedAttitude& v = h.step();
    INFO("set " << k);
    CHECK(v.status == OutputStatus::kDegraded);
    CHECK(v.source == OutputSource::kImu1);
    CHECK(v.automata[3].state == MonitorState::kAlert);
    CHECK(angle_between(v.q, before) < 1e-9);
    CHECK(v.reset_counter == resets);
  }
  const VotedAttitude& back = h.run(0.1, imu2_faulty);
  CHECK(back.status == OutputStatus::kDegraded);
  CHECK(back.source == OutputSource::kImu1);
  // A link silent for link.timeout is lost: then nothing healthy is left.
  const VotedAttitude& lost = h.run(0.06, [&](VoterHarness& x) {
    imu2_faulty(x);
    x.drop(0);
  });
  CHECK(lost.status == OutputStatus::kNoValidOutput);
  CHECK(lost.source == OutputSource::kNone);
}

TEST_CASE("duplex: a run of gyro spikes on one IMU isolates its gyro, and it comes back after",
          "[duplex]") {
  // IMU 2's spike guard drops a sample every 0.2 s for 3 s (a loose connector): each
  // one harmless, the run an intermittent fault (fdir.intermittent: 5 within ~2 s).
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  const double start = h.t();
  int k = 0;
  h.run(3.0, [&](VoterHarness& v) { v.frame(1).estimate.gyro_spike = (k++ % 40) == 0; });
  const MonitorEvent* fault = h.find_fault(Sensor::kGyro, 2);
  REQUIRE(fault != nullptr);
  const double t_d = ns_to_seconds(fault->t_ns) - start;
  INFO("isolated " << t_d << " s after the first spike");
  CHECK(t_d > 0.5);
  CHECK(t_d < 1.5);
  CHECK(h.find_fault(Sensor::kGyro, 1) == nullptr);
  // Healthy again: re-admitted once the count has decayed and the probation held.
  h.run(10.0, [](VoterHarness& v) { v.frame(1).estimate.gyro_spike = false; });
  bool back = false;
  for (const MonitorEvent& e : h.log())
    back = back || (e.sensor == Sensor::kGyro && e.to == MonitorState::kNormal);
  CHECK(back);
}

TEST_CASE("duplex: a gyro spike now and then isolates nothing", "[duplex]") {
  // One dropped sample a second for a minute: each is the spike guard's, none a fault.
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(3.0);
  int k = 0;
  h.run(60.0, [&](VoterHarness& v) { v.frame(1).estimate.gyro_spike = (k++ % 200) == 0; });
  CHECK(h.find(Sensor::kGyro, MonitorState::kFault) == nullptr);
  CHECK(h.find(Sensor::kGyro, MonitorState::kUndecidable) == nullptr);
}
