#include "ftimu/io/replay/flight_bench_options.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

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

bool SimFlightOptions::take(cli::Args& args) {
  if (args.is("--flights"))
    flights = static_cast<int>(args.integer(0, 10000));
  else if (args.is("--seed"))
    seed = static_cast<std::uint64_t>(args.integer(0, 1LL << 40));
  else
    return false;
  return true;
}

void run_jobs(int threads, std::size_t count, const std::function<void(std::size_t)>& work) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::size_t j; (j = next++) < count;) work(j);
    });
  for (auto& t : pool) t.join();
}

}  // namespace ftimu::io
