// The automata of voter.hpp, one transition at a time, with injected time: the
// persistence windows, every transition of A, G, M
// (eqs. 24-35) and of the link automaton, and the fdir configuration.
#include <catch2/catch.hpp>

#include "ftimu/core/config/setting_diff.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "voter_harness.hpp"

using namespace ftimu;
using ftimu::test::VoterHarness;

namespace {
constexpr double kWarm = 2.5;  // past the start-up learning time
}

TEST_CASE("automaton: persistence counts seconds without a break", "[automaton]") {
  detail::Persistence p;
  CHECK_FALSE(p.update(true, 0, 0.02));
  CHECK_FALSE(p.update(true, 10'000'000, 0.02));
  CHECK(p.update(true, 20'000'000, 0.02));
  CHECK_FALSE(p.update(false, 25'000'000, 0.02));  // a break restarts the window
  CHECK_FALSE(p.update(true, 30'000'000, 0.02));
  CHECK(p.update(true, 50'000'000, 0.02));
  detail::Persistence zero;
  CHECK(zero.update(true, 7, 0.0));  // window 0: on the first sample
}

TEST_CASE("automaton: no verdict during the start-up learning time", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(1.5, [](VoterHarness& x) { x.frame(0).sample.accel.x() += 3.0; });
  CHECK(h.log().empty());
}

TEST_CASE("automaton A: Normal -> Alert -> Fault on the IMU whose residual moved", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  REQUIRE(h.log().empty());
  const double t0 = h.t();
  const VotedAttitude& v = h.run(0.2, [](VoterHarness& x) { x.frame(0).sample.accel.x() += 2.0; });
  const MonitorEvent* alert = h.find(Sensor::kAccel, MonitorState::kAlert);
  const MonitorEvent* fault = h.find_fault(Sensor::kAccel, 1);
  REQUIRE(alert);
  REQUIRE(fault);
  CHECK(alert->imu == 0);
  CHECK(fault->imu == 1);
  CHECK(fault->from == MonitorState::kAlert);
  // k_A1 = 20 ms, then k_A3 = 30 ms after the low-passed residual crosses δ_A3.
  CHECK(ns_to_seconds(alert->t_ns) - t0 == Approx(0.02).margin(0.006));
  CHECK(ns_to_seconds(fault->t_ns) - t0 < 0.12);
  CHECK(v.faulty.bits() == 1);
  CHECK(v.source == OutputSource::kImu2);
  CHECK(h.find_fault(Sensor::kAccel, 2) == nullptr);
}

TEST_CASE("automaton A: Alert -> Normal when the disagreement clears (hysteresis)", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  // A disagreement its own filter "predicts" moves no isolation residual: Alert only.
  auto shift = [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 1.0;
    x.frame(0).estimate.accel_predicted.x() += 1.0;
  };
  h.run(0.5, shift);
  CHECK(h.voter().events().empty());
  REQUIRE(h.find(Sensor::kAccel, MonitorState::kAlert));
  // Between δ_A2 and δ_A1 the alert holds ...
  h.run(1.0, [](VoterHarness& x) {
    x.frame(0).sample.accel.x() += 0.45;
    x.frame(0).estimate.accel_predicted.x() += 0.45;
  });
  CHECK(h.find(Sensor::kAccel, MonitorState::kNormal) == nullptr);
  // ... and clears after k_A2 = 0.5 s at or below δ_A2.
  h.run(0.6);
  const MonitorEvent* normal = h.find(Sensor::kAccel, MonitorState::kNormal);
  REQUIRE(normal);
  CHECK(normal->from == MonitorState::kAlert);
  CHECK(h.find_fault(Sensor::kAccel, 1) == nullptr);
}

TEST_CASE("automaton A: Alert -> Undecidable when isolation cannot decide", "[automaton]") {
  SECTION("both readings move, and neither filter nor rigid body explains either") {
    VoterHarness h(2, VoteMode::kDuplex);
    h.run(kWarm);
    const VotedAttitude& v = h.run(0.3, [](VoterHarness& x) {
      x.frame(0).sample.accel.x() += 1.0;
      x.frame(1).sample.accel.x() -= 1.0;
    });
    REQUIRE(h.find(Sensor::kAccel, MonitorState::kUndecidable));
    CHECK(v.status == OutputStatus::kDegraded);
    CHECK(v.faulty.bits() == 0);
  }
  SECTION("an alert that neither clears nor isolates times out") {
    VoterHarness h(2, VoteMode::kDuplex);
    h.run(kWarm);
    auto shift = [](VoterHarness& x) {
      x.frame(0).sample.accel.x() += 1.0;
      x.frame(0).estimate.accel_predicted.x() += 1.0;
    };
    h.run(2.9, shift);
    CHECK(h.find(Sensor::kAccel, MonitorState::kUndecidable) == nullptr);
    const VotedAttitude& v = h.run(0.2, shift);
    REQUIRE(h.find(Sensor::kAccel, MonitorState::kUndecidable));
    CHECK(v.status == OutputStatus::kDegraded);
  }
}

TEST_CASE("automaton A: in a banked manoeuvre the healthy IMU still vouches (rigid-body model)",
          "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  // A roll at 1.2 rad/s: both filters' predicted gravity turns in body y by g·φ̇ ≈ 12 m/s²
  // per s, while a multirotor's accelerometers keep reading along the thrust axis; IMU 2's
  // accelerometer takes a 2 m/s² bias as the roll starts. Against gravity alone the
  // healthy IMU's residual leaves δ_A4 within 0.02 s and both exceed δ_A3 by 0.04 s.
  int k = 0;
  h.run(0.3, [&](VoterHarness& x) {
    const double turned = 12.0 * ++k / 200.0;
    x.frame(0).estimate.accel_predicted.y() += turned;
    x.frame(1).estimate.accel_predicted.y() += turned;
    x.frame(1).sample.accel.y() += 2.0;
  });
  REQUIRE(h.find_fault(Sensor::kAccel, 2));
  CHECK(h.find_fault(Sensor::kAccel, 1) == nullptr);
  CHECK(h.find(Sensor::kAccel, MonitorState::kUndecidable) == nullptr);
}

namespace {
// IMU 2's a_x drifting at 0.2 g/s (the tables' slow drift), `k` samples after its start.
void drift_imu2_ax(VoterHarness& x, int k) {
  x.frame(1).sample.accel.x() += 1.96 * k / 200.0;
}
}  // namespace

TEST_CASE(
    "automaton A: a drift that cancels the gravity model's error in a sustained pitch "
    "isolates the faulty IMU after the pitch, never the healthy one",
    "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  // The vehicle pitches to 20° over 2 s, accelerating: the filters' predicted gravity
  // turns in body x by up to g·sin 20° ≈ 3.3 m/s² while a multirotor's accelerometers
  // keep reading along the thrust axis, less a drag that grows by 0.4 m/s² per s. From
  // the start IMU 2's a_x drifts at 0.2 g/s, nearly as fast as the pitch turns gravity,
  // so against gravity the faulty IMU looks explained throughout, and after ~1.3 s the
  // drag takes the healthy IMU's rigid-body statistic past δ_A3: explained by no model.
  // The rigid-body model has IMU 2 far worse: wait.
  int k = 0;
  auto drift = [&](VoterHarness& x) { drift_imu2_ax(x, k); };
  h.run(2.5, [&](VoterHarness& x) {
    ++k;
    const double t = k / 200.0;
    for (int i = 0; i < 2; ++i) {
      x.frame(i).estimate.accel_predicted.x() += 3.3 * std::min(1.0, t / 2.0);
      x.frame(i).sample.accel.x() -= 0.4 * t;
    }
    drift(x);
  });
  CHECK(h.find_fault(Sensor::kAccel, 1) == nullptr);
  CHECK(h.find_fault(Sensor::kAccel, 2) == nullptr);
  // Level and unaccelerated again: the healthy IMU's plain gravity residual is back to
  // ≈ 0 and vouches, although both baselines still hold the pitch of the moment they parted.
  h.run(0.5, [&](VoterHarness& x) {
    ++k;
    drift(x);
  });
  REQUIRE(h.find_fault(Sensor::kAccel, 2));
  CHECK(h.find_fault(Sensor::kAccel, 1) == nullptr);
}

TEST_CASE(
    "automaton A: an alert that started mid-manoeuvre isolates in steady flight "
    "(unaccelerated model)",
    "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  // IMU 2's a_x drifts at 0.2 g/s from the start of a fast 20° pitch (0.5 s): the IMUs
  // part after 0.15 s, when the pitch had already turned gravity by ~1 m/s², and both
  // baselines keep that. Then steady cruise: a drag of 1.2 m/s² held by a tilt that turns
  // gravity by as much, so the healthy IMU's residual is ≈ 0 again but 1 m/s² from its
  // baseline, and its raw reading 1.2 m/s² from its own: only the unaccelerated model
  // explains it.
  int k = 0;
  auto drift = [&](VoterHarness& x) { drift_imu2_ax(x, k); };
  h.run(0.5, [&](VoterHarness& x) {
    ++k;
    for (int i = 0; i < 2; ++i) x.frame(i).estimate.accel_predicted.x() += 3.3 * k / 100.0;
    drift(x);
  });
  h.run(2.0, [&](VoterHarness& x) {
    ++k;
    for (int i = 0; i < 2; ++i) {
      x.frame(i).estimate.accel_predicted.x() -= 1.2;
      x.frame(i).sample.accel.x() -= 1.2;
    }
    drift(x);
  });
  REQUIRE(h.find_fault(Sensor::kAccel, 2));
  CHECK(h.find_fault(Sensor::kAccel, 1) == nullptr);
}

TEST_CASE("automaton M: a step of the static difference below δ_M1 is learned, not frozen",
          "[automaton]") {
  // The motor currents add each unit's own field when the motors start: a difference of
  // 0.07 |M_E|, between δ_M2 and δ_M1, that the offsets must follow even though it is
  // above the clear threshold, or any further 0.03 would raise an alert.
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  const Vec3 motor = Vec3(0.0, 0.07, 0.0) * VoterHarness::field().norm();
  auto step = [&](VoterHarness& x) { x.frame(1).sample.mag += motor; };
  h.run(60.0, step);
  CHECK(h.find(Sensor::kMag, MonitorState::kAlert) == nullptr);
  CHECK(h.voter().disagreement(Sensor::kMag) < 0.02);
}

TEST_CASE("automaton: a still vehicle that starts moving learns its static differences afresh",
          "[automaton]") {
  // At rest (motors off), then moving with a new static difference of 0.09 |M_E| on the
  // magnetometer (the motor field): relearnt as a running mean it is gone within a second,
  // where the 20 s low-pass alone would leave most of it for tens of seconds.
  auto after = [](bool was_at_rest) {
    VoterHarness h(2, VoteMode::kDuplex);
    // Offsets settled into their low-pass (25 s), standing still or not.
    h.run(kWarm + 25.0, [&](VoterHarness& x) {
      x.frame(0).estimate.at_rest = x.frame(1).estimate.at_rest = was_at_rest;
    });
    const Vec3 motor = Vec3(0.0, 0.09, 0.0) * VoterHarness::field().norm();
    h.run(1.0, [&](VoterHarness& x) {
      x.frame(0).estimate.at_rest = x.frame(1).estimate.at_rest = false;
      x.frame(1).sample.mag += motor;
    });
    return h.voter().disagreement(Sensor::kMag);
  };
  const double relearnt = after(true), low_passed = after(false);
  INFO("disagreement " << relearnt << " after a start from rest, " << low_passed << " without");
  CHECK(relearnt < 0.03);
  CHECK(low_passed > 0.06);
}

TEST_CASE("automaton: one IMU that leaves rest alone is a fault, not a take-off", "[automaton]") {
  // A 0.4 g accelerometer bias on the last IMU of a still vehicle: its filter's rest
  // detector says "moving" and the others' say "still". Learning the offsets afresh (the
  // start of motion) would take the bias into that IMU's offset in one step, so the fault
  // must be isolated, with every sample (2 and 3 IMUs) and with one set in which that IMU's
  // sample is missing right after the onset (the set in which only the others were still).
  for (const int imus : {2, 3}) {
    for (const bool missed : {false, true}) {
      DYNAMIC_SECTION(imus << " IMUs, " << (missed ? "a sample missed" : "every sample")) {
        const VoteMode mode = imus == 2 ? VoteMode::kDuplex : VoteMode::kTriplexUkf;
        const int last = imus - 1;
        VoterHarness h(imus, mode);
        auto still = [&](VoterHarness& x) {
          for (int i = 0; i < imus; ++i) x.frame(i).estimate.at_rest = true;
        };
        h.run(kWarm + 2.0, still);
        int k = 0;
        h.run(0.5, [&](VoterHarness& x) {
          still(x);
          x.frame(last).estimate.at_rest = false;
          x.frame(last).sample.accel.y() += 0.4 * 9.80665;
          if (missed && ++k == 4) x.drop(last);
        });
        const MonitorEvent* f = h.find_fault(Sensor::kAccel, last + 1);
        INFO("log of " << h.log().size() << " transitions");
        CHECK(f != nullptr);
      }
    }
  }
}

TEST_CASE("automaton A: Fault -> Normal after the probation once the fault clears", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  h.run(0.3, [](VoterHarness& x) { x.frame(1).sample.accel.y() -= 2.0; });
  REQUIRE(h.find_fault(Sensor::kAccel, 2));
  h.run(1.9);  // probation is 2 s
  CHECK(h.find(Sensor::kAccel, MonitorState::kNormal) == nullptr);
  const VotedAttitude& v = h.run(0.2);
  const MonitorEvent* back = h.find(Sensor::kAccel, MonitorState::kNormal);
  REQUIRE(back);
  CHECK(back->from == MonitorState::kFault);
  CHECK(v.faulty.bits() == 0);
  CHECK(v.source == OutputSource::kBlend);
}

TEST_CASE("automaton G: a gyro fault is isolated through its own magnetometer", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  const VotedAttitude& v = h.run(0.4, [](VoterHarness& x) { x.frame(1).sample.gyro.x() += 0.5; });
  REQUIRE(h.find(Sensor::kGyro, MonitorState::kAlert));
  const MonitorEvent* f = h.find_fault(Sensor::kGyro, 2);
  REQUIRE(f);
  CHECK(f->imu == 2);
  CHECK(v.faulty.bits() == 2);
  CHECK(h.find_fault(Sensor::kGyro, 1) == nullptr);
}

TEST_CASE(
    "automaton G: Undecidable restarts the isolation test, so a double gyro drift in a "
    "turn leaves the healthy IMU in charge",
    "[automaton]") {
  // Triplex-ukf, IMUs 1 and 2 drifting alike about z at 0.2 rad/s² from the start of a
  // 0.6 rad/s turn. IMU 3 carries a body-fixed hard iron of 0.08 |M_E|, which its gyro's
  // open-loop prediction turns with the body: a healthy error of ~0.05 |M_E| per second
  // of this turn, past δ_G3 before the drifts are, so the first test ends Undecidable.
  // In a fresh window the healthy IMU's error starts from zero and the drifts, fast by
  // then, show within 0.2 s.
  auto run = [](double retry) {
    FdirConfig cfg;
    cfg.undecidable_retry = retry;
    VoterHarness h(3, VoteMode::kTriplexUkf, cfg);
    const Vec3 hard_iron = Vec3(0.08, 0.0, 0.0) * VoterHarness::field().norm();
    double tau = -1.0;  // s since the turn and the drifts started; < 0 before
    auto edit = [&](VoterHarness& x) {
      const double psi = tau >= 0.0 ? 0.6 * tau : 0.0;
      const Mat3 body_to_ned = Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix();
      for (int i = 0; i < 3; ++i) {
        ImuFrame& f = x.frame(i);
        const Vec3 noise = f.sample.mag - VoterHarness::field();
        f.estimate.mag_predicted = body_to_ned.transpose() * VoterHarness::field();
        f.sample.mag = f.estimate.mag_predicted + noise + (i == 2 ? hard_iron : Vec3::Zero());
        f.estimate.q = Quat(body_to_ned);
        if (tau >= 0.0) f.sample.gyro.z() += 0.6 + (i < 2 ? 0.2 * tau : 0.0);
      }
    };
    h.run(kWarm + 1.0, edit);
    tau = 0.0;
    const VotedAttitude& v = h.run(4.0, [&](VoterHarness& x) {
      tau += 1.0 / 200.0;
      edit(x);
    });
    struct Outcome {
      bool undecidable, imu3_isolated;
      std::uint8_t faulty_mask;
    };
    return Outcome{h.find(Sensor::kGyro, MonitorState::kUndecidable) != nullptr,
                   h.find_fault(Sensor::kGyro, 3) != nullptr, v.faulty.bits()};
  };
  const auto retried = run(1.0);
  CHECK(retried.undecidable);
  CHECK(retried.faulty_mask == 0b011);
  CHECK_FALSE(retried.imu3_isolated);
  const auto once = run(1e6);  // one test, run open loop for ever: Undecidable to the end
  CHECK(once.undecidable);
  CHECK(once.faulty_mask == 0);
}

TEST_CASE("automaton M: bias and field norm (eqs. 28, 30) isolate the magnetometer",
          "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  const VotedAttitude& v =
      h.run(0.3, [](VoterHarness& x) { x.frame(0).sample.mag.x() += 0.3 * 48.0; });
  REQUIRE(h.find_fault(Sensor::kMag, 1));
  CHECK(v.faulty.bits() == 1);
}

TEST_CASE("automaton M: the blame never moves to the last magnetometer on its field norm alone",
          "[automaton]") {
  // IMU 2's magnetometer is isolated (a bias); then both units see the same field-norm
  // anomaly (flying past steel: |B| ×1.3 for 3 s). Eq. 30 alone cannot say that IMU 1 is
  // wrong when there is no candidate left to compare it with: before this rule it isolated
  // IMU 1 as well (fault on IMU 2 → fault on IMU 1, the blame moving on a held-back dual-IMU
  // autopilot log) and the output had no magnetometer left to blame the right one.
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  const Vec3 bias(0.3 * 48.0, 0.0, 0.0);
  h.run(0.5, [&](VoterHarness& x) { x.frame(1).sample.mag += bias; });
  REQUIRE(h.find_fault(Sensor::kMag, 2));
  const VotedAttitude& v = h.run(3.0, [&](VoterHarness& x) {
    x.frame(1).sample.mag += bias;
    x.frame(0).sample.mag *= 1.3;
    x.frame(1).sample.mag *= 1.3;
  });
  CHECK(h.find_fault(Sensor::kMag, 1) == nullptr);
  CHECK(v.faulty.bits() == 0x2);
  for (const MonitorEvent& e : h.log())
    if (e.sensor == Sensor::kMag) CHECK(e.imu != 1);
}

TEST_CASE("automaton M: a field-norm anomaly that every magnetometer sees isolates none",
          "[automaton]") {
  // Common mode (issue 18): the same |B| ×1.3 on both units while they also disagree by a
  // small bias is no evidence against either one.
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  h.run(3.0, [](VoterHarness& x) {
    x.frame(0).sample.mag *= 1.3;
    x.frame(1).sample.mag *= 1.3;
  });
  CHECK(h.find_fault(Sensor::kMag, 1) == nullptr);
  CHECK(h.find_fault(Sensor::kMag, 2) == nullptr);
}

TEST_CASE("automaton: a frozen sensor is isolated on its own IMU", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  const Vec3 held = h.frame(1).sample.gyro;
  const VotedAttitude& v = h.run(0.3, [&](VoterHarness& x) { x.frame(1).sample.gyro = held; });
  const MonitorEvent* f = h.find_fault(Sensor::kGyro, 2);
  REQUIRE(f);
  CHECK(v.faulty.bits() == 2);
}

TEST_CASE("automaton link: missed samples, stall, re-admission", "[automaton]") {
  VoterHarness h(2, VoteMode::kDuplex);
  h.run(kWarm);
  // One missed sample: Alert, then Normal again.
  h.prepare();
  h.drop(1);
  h.step();
  REQUIRE(h.find(Sensor::kLink, MonitorState::kAlert));
  h.run(0.1);
  REQUIRE(h.find(Sensor::kLink, MonitorState::kNormal));
  CHECK(h.find_fault(Sensor::kLink, 2) == nullptr);
  // A stall beyond the timeout: fault of that IMU, output from the other.
  const VotedAttitude& v = h.run(0.2, [](VoterHarness& x) { x.drop(1); });
  const MonitorEvent* f = h.find_fault(Sensor::kLink, 2);
  REQUIRE(f);
  CHECK(f->unit == 2);
  CHECK(v.faulty.bits() == 2);
  CHECK(v.source == OutputSource::kImu1);
  // Back after a probation of continuous samples.
  // The missed-sample average decays below half its limit (~0.6 s), then 1 s of probation.
  const VotedAttitude& back = h.run(2.0);
  const MonitorEvent* normal = nullptr;
  for (const MonitorEvent& e : h.log())
    if (e.sensor == Sensor::kLink && e.from == MonitorState::kFault && e.unit == 2) normal = &e;
  REQUIRE(normal);
  CHECK(normal->to == MonitorState::kNormal);
  CHECK(back.faulty.bits() == 0);
}

TEST_CASE("fdir config: the shipped file holds the struct defaults", "[automaton][config]") {
  // Key by key from the rows (core/setting.hpp): a field without a row cannot exist.
  const Config c = io::load_config(std::string(FTIMU_SOURCE_DIR) + "/config/ftimu.yaml");
  const Config d;
  std::string differing;
  for (const SettingChange& k : setting_changes(c, d)) differing += k.key + " ";
  CHECK(differing == "");
  CHECK(c.fdir == d.fdir);
  CHECK(c.pairing == d.pairing);
  CHECK(validate(d.fdir).empty());
  // The three automata start from their own rows, not from SensorFdirConfig's zeros.
  CHECK(d.fdir.accel.alert_threshold == 0.6);
  CHECK(d.fdir.gyro.fault_threshold == 0.03);
  CHECK(d.fdir.mag.norm_fault_threshold == 0.12);
}

TEST_CASE("fdir config: ranges and hysteresis are enforced with key paths", "[automaton][config]") {
  FdirConfig c;
  c.accel.clear_threshold = 1.0;  // above alert_threshold 0.6
  c.gyro.fault_window = -1.0;
  c.link.missed_fraction = 0.0;
  const auto issues = validate(c);
  auto has = [&](const std::string& key) {
    for (const auto& i : issues)
      if (i.key == key) return true;
    return false;
  };
  CHECK(has("fdir.accel.clear_threshold"));
  CHECK(has("fdir.gyro.fault_window"));
  CHECK(has("fdir.link.missed_fraction"));
  CHECK(issues.size() == 3);
  std::string text;
  try {
    io::load_config_text("fdir:\n  accel:\n    alert_treshold: 1\n", "c.yaml");
  } catch (const io::ConfigError& e) {
    text = e.what();
  }
  CHECK(text.find("fdir.accel.alert_treshold") != std::string::npos);
}
