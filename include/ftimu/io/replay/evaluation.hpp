// Accuracy evaluation of the single-IMU filter on recorded data with a reference
// (BROAD trials with optical truth, a PX4 flight with the autopilot's estimate).
// Shared by the `ftimu-eval` tool and the accuracy regression test.
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/estimation/attitude_metrics.hpp"
#include "ftimu/core/estimation/filter_config.hpp"

namespace ftimu::io {

// $FTIMU_DATA_DIR if set, else the repository's `tests/data` (the source tree's path,
// fixed at compile time; tests/data/README.md lists the recordings and their licences).
std::string default_data_dir();

struct TrialResult {
  std::string name;
  double duration_s = 0.0;
  HeadingFreeError error;  // over the rows marked `moving`
  std::vector<double> t;   // per IMU row, s
  std::vector<double> error_all;
  std::vector<Quat> truth;  // per IMU row (NaN where tracking was lost)  // total error (heading
                            // offset removed) on every tracked row, rad
};

// One BROAD trial folder: imu1.csv.gz + truth.csv.gz (t,qw,qx,qy,qz,moving).
// `trace`, when given, receives the filter's estimate for every IMU row.
TrialResult evaluate_broad_trial(const std::string& dir, const FilterConfig& config,
                                 std::vector<AttitudeEstimate>* trace = nullptr);

// The six BROAD trials under `broad_dir`, sorted by name.
std::vector<std::string> broad_trials(const std::string& broad_dir);

struct ReferenceFlightResult {
  EulerRms rms;  // roll, pitch, heading against the reference, rad
  double duration_s = 0.0;
  std::size_t rows = 0;
};

// A flight folder with imu1.csv.gz and reference.csv.gz (the autopilot's attitude),
// compared after the filter's first `settle_s` seconds.
ReferenceFlightResult evaluate_reference_flight(const std::string& dir, const FilterConfig& config,
                                                double settle_s = 10.0);

}  // namespace ftimu::io
