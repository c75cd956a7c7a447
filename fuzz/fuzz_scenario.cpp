// The simulator's scenario loader. Bad input must come out as io::ScenarioError
// and nothing else (any other exception escapes and is a crash). A scenario that
// loads, once resolved as ftimu-sim resolves it, must write back as YAML that
// loads to the same scenario (the promise of sim_scenario_to_yaml): written
// twice, the text is the same.
#include <cstdint>
#include <string>

#include "ftimu/io/sim/sim_scenario.hpp"
#include "fuzz_check.hpp"

using namespace ftimu;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::Scenario s;
  try {
    s = io::parse_sim_scenario(text, "fuzz.yaml");
  } catch (const io::ScenarioError& e) {
    FUZZ_CHECK(!e.errors().empty());
    return 0;
  }
  s = sim::resolve(s);
  const std::string yaml = io::sim_scenario_to_yaml(s);
  sim::Scenario back;
  try {
    back = io::parse_sim_scenario(yaml, "written.yaml");
  } catch (const io::ScenarioError& e) {
    std::fprintf(stderr, "written scenario does not load:\n%s\n---\n%s", e.what(), yaml.c_str());
    FUZZ_CHECK(false);
  }
  FUZZ_CHECK(io::sim_scenario_to_yaml(back) == yaml);
  return 0;
}
