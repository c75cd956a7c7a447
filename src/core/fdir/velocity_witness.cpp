// The gyro's velocity witness (velocity_witness.hpp says why).
#include "ftimu/core/fdir/velocity_witness.hpp"

namespace ftimu::detail {

void VelocityWitness::start(const Vec3& still_reading) {
  gravity = still_reading;
  velocity.setZero();
  age = 0.0;
}

void VelocityWitness::advance(const Quat& turn, const Vec3& accel, double dt) {
  if (!started() || !(dt > 0.0)) return;
  gravity = turn * gravity;
  velocity = turn * velocity + (accel - gravity) * dt;
  age += dt;
}

}  // namespace ftimu::detail
