// What the monitor has learned about this vehicle's IMUs, saved and restored across a
// daemon restart (issue 19, item 3; core/protocol/warm_state.hpp): the learned static
// differences of each sensor (offsets, operating points, the gyros' b̂_0i), the healthy
// spreads of every isolation residual, of the velocity witness and of every pair's
// disagreement. Relearned from scratch, the offsets take offset_time_constant and the
// spreads spread.time_constant (tens of seconds) while the automata judge on priors.
// Not the automata's states (Normal after a restart: a fault isolated before is found
// again by the same evidence) and not the alignments (restore_alignment), nor the lever
// arms, clock lags and magnetometer scales, which their estimators learn again in flight.
//
// One field list (visit_learning) serves both ways; the bytes are this build's own, as
// the warm state file is (its header rejects another build's).
#include <cmath>
#include <cstring>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {
namespace {

class LearningWriter {
 public:
  explicit LearningWriter(std::span<std::uint8_t, FaultTolerantVoter::kLearningBytes> out)
      : out_(out) {}
  void operator()(double d) { raw(&d, sizeof d); }
  void operator()(bool b) {
    const std::uint8_t c = b ? 1 : 0;
    raw(&c, 1);
  }
  void operator()(const Vec3& v) {
    for (int i = 0; i < 3; ++i) (*this)(v[i]);
  }
  void operator()(const detail::HealthySpread& s) {
    (*this)(s.mean_square);
    (*this)(s.age);
  }
  bool ok() const { return ok_; }

 private:
  void raw(const void* p, std::size_t n) {
    if (!ok_ || used_ + n > out_.size()) {
      ok_ = false;
      return;
    }
    std::memcpy(out_.data() + used_, p, n);
    used_ += n;
  }
  std::span<std::uint8_t, FaultTolerantVoter::kLearningBytes> out_;
  std::size_t used_ = 0;
  bool ok_ = true;
};

// Reads what LearningWriter wrote; any number not finite (or a negative mean square or
// age, a flag not 0/1) makes the whole read fail.
class LearningReader {
 public:
  explicit LearningReader(std::span<const std::uint8_t, FaultTolerantVoter::kLearningBytes> in)
      : in_(in) {}
  void operator()(double& d) {
    raw(&d, sizeof d);
    ok_ = ok_ && std::isfinite(d);
  }
  void operator()(bool& b) {
    std::uint8_t c = 0;
    raw(&c, 1);
    ok_ = ok_ && c <= 1;
    b = c == 1;
  }
  void operator()(Vec3& v) {
    for (int i = 0; i < 3; ++i) (*this)(v[i]);
  }
  void operator()(detail::HealthySpread& s) {
    (*this)(s.mean_square);
    (*this)(s.age);
    ok_ = ok_ && (s.mean_square.array() >= 0.0).all() && s.age >= 0.0;
  }
  bool ok() const { return ok_; }

 private:
  void raw(void* p, std::size_t n) {
    if (!ok_ || used_ + n > in_.size()) {
      ok_ = false;
      return;
    }
    std::memcpy(p, in_.data() + used_, n);
    used_ += n;
  }
  std::span<const std::uint8_t, FaultTolerantVoter::kLearningBytes> in_;
  std::size_t used_ = 0;
  bool ok_ = true;
};

}  // namespace

template <class Self, class Archive>
void FaultTolerantVoter::visit_learning(Self& v, Archive& ar) {
  for (int i = 0; i < v.imu_count_; ++i) {
    auto& c = v.ch_[static_cast<std::size_t>(i)];
    for (auto& k : c.sensors) {
      ar(k.offset);
      ar(k.op);
    }
    ar(c.offset_age);
    ar(c.bias_ref);
    ar(c.bias_ref_valid);
    for (auto& path : c.res) {
      for (auto& s : path.spread) ar(s);
      for (auto& lag : path.apart_lag) ar(lag);
    }
    for (auto& s : c.probe_spread) ar(s);
  }
  for (auto& a : v.automata_)
    for (auto& p : a.pairs) {
      ar(p.raw);
      ar(p.slow);
    }
}

bool FaultTolerantVoter::save_learning(std::span<std::uint8_t, kLearningBytes> out) const {
  LearningWriter w(out);
  visit_learning(*this, w);
  return w.ok();
}

bool FaultTolerantVoter::restore_learning(std::span<const std::uint8_t, kLearningBytes> in) {
  // Read into a copy: a failed read leaves this voter as it was.
  FaultTolerantVoter probe = *this;
  LearningReader r(in);
  visit_learning(probe, r);
  if (!r.ok()) return false;
  ch_ = probe.ch_;
  automata_ = probe.automata_;
  return true;
}

}  // namespace ftimu
