// Simulator scenarios in YAML (config/sim/*.yaml, ftimu-sim --scenario, and the
// scenario.yaml that ftimu-sim writes beside its logs). The format is described
// in docs/SIMULATOR.md; every key maps to a field of ftimu::sim::Scenario.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "ftimu/sim/scenario.hpp"

namespace ftimu::io {

// All the problems of one scenario file, each "FILE:LINE:COL: key.path: message";
// what() lists them one per line.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> errors);
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

// Reads a scenario file. Keys left out keep the defaults of sim::Scenario. Unknown
// keys, wrong types and out-of-range values are collected, then thrown together.
sim::Scenario load_sim_scenario(const std::string& path);
// The same from text; `name` stands for the file name in messages.
sim::Scenario parse_sim_scenario(const std::string& text, const std::string& name);
// Overlays a YAML text on `base` (keys present replace values of base).
sim::Scenario parse_sim_scenario(const std::string& text, const std::string& name,
                                 const sim::Scenario& base);

// Every value of a (resolved) scenario as YAML; parse_sim_scenario of it gives
// back the same scenario, bit for bit.
std::string sim_scenario_to_yaml(const sim::Scenario& s);

}  // namespace ftimu::io
