// The options both recorded-flight benchmarks take (ftimu-bench-flights,
// ftimu-bench-spikes): where the flights are, the configuration, the report and the
// threads. One parser, so the two tools read them alike.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/common/cli.hpp"

namespace ftimu::io {

struct FlightBenchOptions {
  FlightBenchOptions();
  std::string data;         // folder of flights (default: the data folder's ansfl-mimu/)
  std::string config_path;  // empty: the built-in defaults (= config/ftimu.yaml)
  std::string report;       // empty: standard output
  int threads = 1;          // default: every hardware thread

  // Takes the current option of `args` if it is --data, --config, --report or
  // --threads (its value too); false for any other.
  bool take(cli::Args& args);
  // The configuration to run: config_path loaded (start-up errors throw), or defaults.
  Config config() const;
  // `text` to standard output, or to the report file with one line on stderr saying
  // what `tool` wrote there (`what`: "312 runs of 13 flights"); throws when it cannot.
  void write_report(const std::string& text, const char* tool, const std::string& what) const;
};

// The simulated flights a benchmark flies besides (ftimu-bench-availability,
// ftimu-bench-preflight): how many, and the first seed.
struct SimFlightOptions {
  int flights = 10;
  std::uint64_t seed = 0;
  // Takes --flights N or --seed S (its value too); false for any other option.
  bool take(cli::Args& args);
};

// work(0) .. work(count - 1) on `threads` threads, each job taken by the next free one.
void run_jobs(int threads, std::size_t count, const std::function<void(std::size_t)>& work);

}  // namespace ftimu::io
