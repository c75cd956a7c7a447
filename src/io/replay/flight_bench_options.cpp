#include "ftimu/io/replay/flight_bench_options.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/replay/evaluation.hpp"

namespace ftimu::io {

FlightBenchOptions::FlightBenchOptions()
    : data(default_data_dir() + "/ansfl-mimu"),
      threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))) {}

bool FlightBenchOptions::take(cli::Args& args) {
  if (args.is("--data"))
    data = args.value();
  else if (args.is("--config"))
    config_path = args.value();
  else if (args.is("--report"))
    report = args.value();
  else if (args.is("--threads"))
    threads = static_cast<int>(args.integer(1, 64));
  else
    return false;
  return true;
}

void FlightBenchOptions::write_report(const std::string& text, const char* tool,
                                      const std::string& what) const {
  if (report.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  std::FILE* f = std::fopen(report.c_str(), "w");
  if (!f) throw std::runtime_error(report + ": cannot write");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  std::fprintf(stderr, "%s: %s, report in %s\n", tool, what.c_str(), report.c_str());
}

Config FlightBenchOptions::config() const {
  return config_path.empty() ? Config{} : load_config(config_path);
}

}  // namespace ftimu::io
