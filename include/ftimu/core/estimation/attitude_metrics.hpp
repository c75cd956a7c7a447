// Attitude error metrics for evaluating a filter against a reference (pure).
#pragma once

#include <cstddef>
#include <vector>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu {

// Total orientation error after removing one constant heading offset (a rotation
// about the earth's vertical), as in the BROAD benchmark: the offset is the one
// that minimises the RMS of the total error angle over the rows used.
struct HeadingFreeError {
  double rmse_rad = 0.0;              // RMS of the total error angle over the rows used
  double inclination_rmse_rad = 0.0;  // RMS of its roll/pitch part (heading-free by nature)
  double max_rad = 0.0;
  double heading_offset_rad = 0.0;  // the removed offset, earth z
  std::size_t rows = 0;
  std::vector<double> error_rad;  // per input row (NaN where not used)
};

// `use[i]` selects the rows that count; rows with non-finite quaternions are skipped.
HeadingFreeError heading_free_error(const std::vector<Quat>& estimate,
                                    const std::vector<Quat>& reference,
                                    const std::vector<bool>& use);

// Inclination error angle: the angle between the estimated and reference earth
// vertical in the body frame, rad (insensitive to heading).
double inclination_error(const Quat& estimate, const Quat& reference);

// RMS differences of roll, pitch and heading (heading after one constant offset,
// the circular mean of the differences), rad.
struct EulerRms {
  double roll = 0.0, pitch = 0.0, heading = 0.0, heading_offset = 0.0;
  std::size_t rows = 0;
};
EulerRms euler_rms(const std::vector<Quat>& estimate, const std::vector<Quat>& reference,
                   const std::vector<bool>& use);

}  // namespace ftimu
