#include "ftimu/core/estimation/accel_prefilter.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu {
namespace {

// (m/s²)²: below any accelerometer's noise; keeps the ratio finite for a perfect sensor.
constexpr double kMinSpread = 1e-12;

}  // namespace

void restart_prefilter(AccelPrefilterState& s, const Vec3& force, double weight,
                       double spread_prior) {
  // What the motion has shown of its spreads stays: the vehicle did not change.
  const double spread = std::max(s.spread, spread_prior), leak = s.leak;
  s = AccelPrefilterState{};
  s.lp1 = s.lp2 = PlainVec3::of(force * weight);
  s.weight1 = s.weight2 = weight;
  s.age = weight > 0.0 ? kTrustedAge : 0.0;
  s.spread = spread;
  s.leak = leak;
}

Vec3 prefilter_output(const AccelPrefilterState& s) {
  return s.weight2 > 0.0 ? Vec3(s.lp2.view() / s.weight2) : Vec3::Zero();
}

PrefilteredAccel step_prefilter(AccelPrefilterState& s, const Mat3& to_strapdown, const Vec3& accel,
                                const Vec3& bias, double dt, double tau) {
  const double keep = exp_neg(dt / tau);
  const double k = 1.0 - keep;
  const Vec3 force = to_strapdown * accel;
  auto lp1 = s.lp1.view();
  auto lp2 = s.lp2.view();
  lp1 += k * (force - lp1);
  lp2 += k * (lp1 - lp2);
  s.weight1 += k * (1.0 - s.weight1);
  s.weight2 += k * (s.weight1 - s.weight2);
  const double w = s.weight2;  // > 0 from the first sample on
  const Vec3 first = lp1 / s.weight1;
  const Vec3 mean = lp2 / w;
  s.spread += k * ((force - first).squaredNorm() / 3.0 - s.spread);
  s.leak += k * ((first - mean).squaredNorm() / 3.0 - s.leak);
  s.age += dt;

  // The lag's memory (header): a turn of q_g's frame u seconds ago weighs H(u) in the
  // output's lag. With an empty start the normalised kernel's tail is (H(u) − H(T))/w2,
  // and 1 − w2 = H(T): the plain integrals since the start take H(T)'s share out again.
  const Vec3 frame_bias = to_strapdown * bias;
  auto f1 = s.frame1.view();
  auto f2 = s.frame2.view();
  auto b1 = s.bias1.view();
  auto b2 = s.bias2.view();
  f1 = keep * f1 + dt * to_strapdown;
  f2 += k * (f1 - f2);
  b1 = keep * b1 + dt * frame_bias;
  b2 += k * (b1 - b2);
  if (w < 1.0) {  // they weigh 1 − w2: nothing once a start was trusted or has faded out
    s.frame_total.view() += dt * to_strapdown;
    s.bias_total.view() += dt * frame_bias;
  }
  const Mat3 frame = (f1 + f2 - (1.0 - w) * s.frame_total.view()) / w;
  const Vec3 integrated = (b1 + b2 - (1.0 - w) * s.bias_total.view()) / w;

  PrefilteredAccel out;
  const Mat3 to_body = to_strapdown.transpose();
  out.force = to_body * mean;
  const double output_error = s.leak * s.leak / std::max(s.spread, kMinSpread);
  out.var = output_error * tau / dt + s.spread * 16.0 * tau / (3.0 * std::max(s.age, dt));
  out.lag_per_bias = to_body * frame;
  out.lag = to_body * (frame * bias - integrated);
  return out;
}

bool is_valid(const AccelPrefilterState& s) {
  const auto unit_interval = [](double x) { return x >= 0.0 && x <= 1.0; };
  return s.lp1.all_finite() && s.lp2.all_finite() && unit_interval(s.weight1) &&
         unit_interval(s.weight2) && std::isfinite(s.spread) && s.spread >= 0.0 &&
         std::isfinite(s.leak) && s.leak >= 0.0 && std::isfinite(s.age) && s.age >= 0.0 &&
         s.frame1.all_finite() && s.frame2.all_finite() && s.frame_total.all_finite() &&
         s.bias1.all_finite() && s.bias2.all_finite() && s.bias_total.all_finite();
}

}  // namespace ftimu
