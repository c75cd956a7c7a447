#include "ftimu/core/estimation/tilt_check.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu {
namespace {

// The slope at the window's start of the least-squares fit c0 + c1·τ + c2·τ² of the
// horizontal velocity, m/s²: the tilt leak g·sin δ of the window's starting attitude. The
// τ² term takes the leak of a bias error (g·δb·τ²/2), which grows in the window as the
// gyro-turned attitude drifts; a bounded, oscillating true velocity projects onto the
// three terms far less than onto its two end points.
double leak_rate(const TiltCheckState& s) {
  const double* m = s.tau_sums;
  Eigen::Matrix3d A;
  A << m[0], m[1], m[2], m[1], m[2], m[3], m[2], m[3], m[4];
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  if (!lu.isInvertible()) return std::numeric_limits<double>::infinity();
  double sq = 0.0;
  for (int a = 0; a < 2; ++a) {
    const Vec3 c = lu.solve(Vec3(s.v_sums[a][0], s.v_sums[a][1], s.v_sums[a][2]));
    sq += c(1) * c(1);
  }
  return std::sqrt(sq);
}

}  // namespace

TiltCheckLimits tilt_check_limits(double window_s, double tilt, double gravity) {
  TiltCheckLimits l;
  if (!(window_s > 0.0)) return l;
  l.window_ns = static_cast<std::int64_t>(std::llround(window_s * 1e9));
  l.slope = gravity * tilt;
  l.still_angle = 0.5 * tilt;
  return l;
}

void start_tilt_check(TiltCheckState& s, std::int64_t t_ns, bool aligned,
                      const TiltCheckLimits& limits) {
  s = TiltCheckState{};
  s.aligned = aligned || limits.window_ns == 0;
  s.window_start_ns = t_ns;
}

void add_tilt_step(TiltCheckState& s, const TiltCheckLimits& limits, std::int64_t t_ns, double dt,
                   const Quat& filter_q, const Vec3& rate, const Vec3& accel) {
  if (s.aligned) return;
  if (limits.window_ns == 0) {
    s.aligned = true;  // the test was switched off by a reload
    return;
  }
  if (!accel.allFinite() || !rate.allFinite()) return;
  auto q = s.q.view();
  if (!s.window_open) {
    const int passes = s.passes;
    s = TiltCheckState{};
    s.aligned = false;
    s.passes = passes;
    s.q = PlainQuat::of(filter_q);
    s.window_start_ns = t_ns;
    s.window_open = true;
  } else {
    q = unit(q * quat_exp(rate * dt));
  }
  const Vec3 f = body_to_earth(q) * accel;
  s.velocity[0] += f.x() * dt;
  s.velocity[1] += f.y() * dt;
  const double tau = 1e-9 * static_cast<double>(t_ns - s.window_start_ns);
  double p = 1.0;
  for (int k = 0; k < 5; ++k, p *= tau) {
    s.tau_sums[k] += p;
    if (k < 3)
      for (int a = 0; a < 2; ++a) s.v_sums[a][k] += p * s.velocity[a];
  }
  if (t_ns - s.window_start_ns < limits.window_ns) return;
  s.window_open = false;  // the next step takes the filter's attitude then
  s.passes = leak_rate(s) <= limits.slope ? s.passes + 1 : 0;
  s.aligned = s.passes >= kTiltPasses;
}

void add_still_tilt(TiltCheckState& s, const TiltCheckLimits& limits, double angle) {
  if (!s.aligned && angle <= limits.still_angle) s.aligned = true;
}

}  // namespace ftimu
