// The paper's 45 fault rows (Tables I and II: nine sensor axes × bias, slow drift,
// fast drift, zero, frozen), with its mean detection time and largest attitude
// displacement for each, and the fault each row injects. One table for the FDIR
// benchmark (ftimu-bench-fdir) and for the detection times ftimu-tune expects at the
// thresholds it writes.
//
// Magnitudes as docs/PAPER-NOTES.md reads them, in the units of docs/CONVENTIONS.md:
// accelerometer bias 0.2 g, gyro bias 1.74 rad/s, drifts 0.2 and 1.0 per second of the
// sensor's unit (g, rad/s, |M_E|). The paper's M_y and M_z "fast" drifts read 0.2/s
// (sic); 1.0/s is injected as for the other sensors.
#pragma once

#include <span>

#include "ftimu/sim/fault.hpp"

namespace ftimu::sim {

struct PaperFaultRow {
  const char* symbol;  // the paper's name of the axis: "a_x", "Ω_p", "M_z"
  Sensor sensor;
  FaultAxis axis;
  FaultType type;           // bias, drift (slow or fast by value), zero, frozen
  const char* label;        // "bias", "slow drift", "fast drift", "zero", "frozen"
  double value;             // bias, or drift slope per second; 0 for zero and frozen
  double paper_td;          // s, the paper's mean detection time
  double paper_emax;        // rad, the paper's largest displacement of the voted attitude
  const char* paper_angle;  // the angle it was largest in: "φ", "θ", "ψ"
};

// The 45 rows, sensor axis by sensor axis (a_x, a_y, a_z, Ω_p, .., M_z), five faults each.
std::span<const PaperFaultRow> paper_fault_rows();

// The row's fault on `imu` (1-based) from `t_start` s on.
FaultSpec paper_fault(const PaperFaultRow& row, int imu, double t_start);

}  // namespace ftimu::sim
