// The ingress path of one IMU link: any byte stream → MAVLink frames → IMU samples →
// the plausibility gate (sample_gate.hpp) → the attitude filter, as the daemon's
// reader does (step_frame). Checks what issue 23 promises: a sample the gate lets
// through is finite and within the configured ranges, its gyro step within the bound
// unless the gate says it took a step that stayed; every sample is accepted or
// counted once by reason; and whatever the bytes, the filter's attitude stays a unit
// quaternion with finite rates. First input byte: the host time between samples
// ((byte + 1) · 50 µs, 50 µs to 12.8 ms), so the step bound is tried at every rate.
#include <cmath>
#include <cstdint>
#include <span>

#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/core/protocol/mavlink.hpp"
#include "fuzz_check.hpp"

using namespace ftimu;

namespace {

bool within(const Vec3& v, double range) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= range;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::int64_t period_ns = (static_cast<std::int64_t>(data[0]) + 1) * 50'000;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const FilterConfig config;  // the shipped defaults
  const IngressConfig& in = config.ingress;
  SampleGate gate(in);
  AttitudeFilter filter(config);
  MavlinkImuStream stream;
  std::uint64_t samples = 0, accepted = 0;
  std::int64_t t = 0;
  bool have_last = false;
  Vec3 last_gyro = Vec3::Zero();
  std::int64_t last_t = 0;
  stream.feed(bytes, 0, [&](const MavlinkImuReading& r) {
    t += period_ns;
    ImuSample s = r.sample;
    s.t_ns = t;
    ++samples;
    ImuFrame frame;
    if (!step_frame(gate, filter, s, frame)) return;
    ++accepted;
    const ImuSample& a = frame.sample;
    FUZZ_CHECK(within(a.accel, in.accel_range));
    FUZZ_CHECK(within(a.gyro, in.gyro_range));
    if (a.mag_valid) FUZZ_CHECK(within(a.mag, in.mag_range));
    if (have_last && !gate.took_step()) {
      const double dt = 1e-9 * static_cast<double>(a.t_ns - last_t);
      const double bound = std::max(in.min_gyro_step, in.max_angular_accel * dt);
      FUZZ_CHECK((a.gyro - last_gyro).cwiseAbs().maxCoeff() <= bound * (1.0 + 1e-12));
    }
    have_last = true, last_gyro = a.gyro, last_t = a.t_ns;
    const AttitudeEstimate& e = frame.estimate;
    FUZZ_CHECK(e.q.coeffs().allFinite() && std::abs(e.q.norm() - 1.0) < 1e-6);
    FUZZ_CHECK(e.rate.allFinite());
  });
  FUZZ_CHECK(gate.counters().rejected() + accepted == samples);
  return 0;
}
