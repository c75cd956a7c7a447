#include "ftimu/io/replay/flight_bench_options.hpp"

#include <algorithm>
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

Config FlightBenchOptions::config() const {
  return config_path.empty() ? Config{} : load_config(config_path);
}

}  // namespace ftimu::io
