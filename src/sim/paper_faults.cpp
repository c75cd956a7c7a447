#include "ftimu/sim/paper_faults.hpp"

#include <array>

namespace ftimu::sim {

namespace {

struct PaperFigures {
  double td, emax;
  const char* angle;
};

struct SensorAxis {
  const char* symbol;
  Sensor sensor;
  FaultAxis axis;
};

constexpr std::array<SensorAxis, 9> kAxes = {{{"a_x", Sensor::kAccel, FaultAxis::x},
                                              {"a_y", Sensor::kAccel, FaultAxis::y},
                                              {"a_z", Sensor::kAccel, FaultAxis::z},
                                              {"Ω_p", Sensor::kGyro, FaultAxis::x},
                                              {"Ω_q", Sensor::kGyro, FaultAxis::y},
                                              {"Ω_r", Sensor::kGyro, FaultAxis::z},
                                              {"M_x", Sensor::kMag, FaultAxis::x},
                                              {"M_y", Sensor::kMag, FaultAxis::y},
                                              {"M_z", Sensor::kMag, FaultAxis::z}}};

// Tables I and II: per axis, bias, slow drift, fast drift, zero, frozen.
constexpr PaperFigures kPaper[9][5] = {{{0.092, 0.066, "θ"},
                                        {0.610, 0.055, "θ"},
                                        {0.205, 0.062, "θ"},
                                        {0.076, 0.122, "θ"},
                                        {0.313, 0.086, "θ"}},
                                       {{0.094, 0.073, "φ"},
                                        {1.071, 0.125, "θ"},
                                        {0.209, 0.070, "φ"},
                                        {0.184, 0.152, "φ"},
                                        {0.243, 0.073, "φ"}},
                                       {{0.077, 0.007, "θ"},
                                        {0.421, 0.007, "ψ"},
                                        {0.167, 0.007, "θ"},
                                        {0.060, 0.020, "θ"},
                                        {0.437, 0.005, "θ"}},
                                       {{0.267, 0.048, "φ"},
                                        {2.787, 0.012, "θ"},
                                        {0.999, 0.019, "φ"},
                                        {1.285, 0.037, "φ"},
                                        {0.566, 0.040, "φ"}},
                                       {{0.245, 0.048, "θ"},
                                        {2.643, 0.012, "θ"},
                                        {0.954, 0.020, "θ"},
                                        {0.846, 0.034, "θ"},
                                        {0.963, 0.034, "θ"}},
                                       {{0.336, 0.154, "ψ"},
                                        {2.075, 0.026, "ψ"},
                                        {0.918, 0.071, "ψ"},
                                        {0.587, 0.109, "ψ"},
                                        {0.888, 0.124, "ψ"}},
                                       {{0.107, 0.010, "θ"},
                                        {0.734, 0.013, "ψ"},
                                        {0.234, 0.011, "θ"},
                                        {1.339, 0.188, "ψ"},
                                        {0.365, 0.008, "θ"}},
                                       {{0.098, 0.043, "ψ"},
                                        {0.650, 0.060, "ψ"},
                                        {0.650, 0.047, "ψ"},
                                        {0.231, 0.040, "ψ"},
                                        {0.435, 0.044, "ψ"}},
                                       {{0.153, 0.009, "θ"},
                                        {0.802, 0.010, "θ"},
                                        {0.256, 0.009, "θ"},
                                        {0.075, 0.028, "θ"},
                                        {0.570, 0.006, "θ"}}};

constexpr std::array<FaultType, 5> kTypes = {FaultType::bias, FaultType::drift, FaultType::drift,
                                             FaultType::zero, FaultType::frozen};
constexpr std::array<const char*, 5> kLabels = {"bias", "slow drift", "fast drift", "zero",
                                                "frozen"};

constexpr std::array<PaperFaultRow, 45> make_rows() {
  std::array<PaperFaultRow, 45> rows{};
  for (std::size_t s = 0; s < kAxes.size(); ++s) {
    const double bias = kAxes[s].sensor == Sensor::kGyro ? 1.74 : 0.2;
    const std::array<double, 5> values = {bias, 0.2, 1.0, 0.0, 0.0};
    for (std::size_t f = 0; f < 5; ++f)
      rows[s * 5 + f] = {kAxes[s].symbol, kAxes[s].sensor,   kAxes[s].axis,
                         kTypes[f],       kLabels[f],        values[f],
                         kPaper[s][f].td, kPaper[s][f].emax, kPaper[s][f].angle};
  }
  return rows;
}

constexpr std::array<PaperFaultRow, 45> kRows = make_rows();

}  // namespace

std::span<const PaperFaultRow> paper_fault_rows() {
  return kRows;
}

FaultSpec paper_fault(const PaperFaultRow& row, int imu, double t_start) {
  FaultSpec f;
  f.imu = imu;
  f.sensor = row.sensor;
  f.axis = row.axis;
  f.type = row.type;
  f.t_start = t_start;
  f.value = row.value;
  return f;
}

}  // namespace ftimu::sim
