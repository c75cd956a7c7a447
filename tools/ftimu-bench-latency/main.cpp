// ftimu-bench-latency: end-to-end latency of ftimud, from the last byte of an
// IMU frame written into a pseudo-terminal to the datagram it produced being
// received on loopback UDP. The daemon runs in this process with its real
// threads (readers, voter, housekeeping); the writer paces frames of a
// simulated flight at the given rate; a subscriber thread receives.
//
//   ftimu-bench-latency [--rate HZ] [--duration S] [--imus 2|3] [--protocol mavlink|native]
//                       [--priority N]
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include "ftimu/client.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/daemon.hpp"
#include "ftimu/io/sim/imu_emulator.hpp"

namespace {

struct Rx {
  std::int64_t sample_ns;
  std::int64_t recv_ns;
};

// The writer stands for the IMU boards and the receiver for the controller: with
// --priority they run SCHED_FIFO like the daemon's threads (one above / below), so
// what is measured is the daemon, not a starved test harness.
void realtime(int priority) {
  if (priority <= 0) return;
  sched_param p{};
  p.sched_priority = priority;
  if (::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) != 0)
    std::fprintf(stderr, "ftimu-bench-latency: SCHED_FIFO %d refused; timing is best effort\n",
                 priority);
}

double pct(const std::vector<std::int64_t>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return static_cast<double>(v[i]) * 1e-3;
}

constexpr const char* kUsage =
    "usage: ftimu-bench-latency [--rate HZ] [--duration S] [--imus 2|3] [--protocol "
    "mavlink|native]\n"
    "                           [--priority N]\n";

int run(ftimu::cli::Args& args) {
  double rate = 200.0, duration = 60.0;
  int imus = 2, priority = 0;
  ftimu::ImuProtocol protocol = ftimu::ImuProtocol::kMavlink;
  while (args.next()) {
    if (args.is("--rate"))
      rate = args.number(10.0, 4000.0);
    else if (args.is("--duration"))
      duration = args.number(1e-3, 1e9);
    else if (args.is("--imus"))
      imus = static_cast<int>(args.integer(2, 3));
    else if (args.is("--priority"))
      priority = static_cast<int>(args.integer(0, 99));
    else if (args.is("--protocol")) {
      const std::string v = args.value();
      if (v == "mavlink")
        protocol = ftimu::ImuProtocol::kMavlink;
      else if (v == "native")
        protocol = ftimu::ImuProtocol::kNative;
      else
        throw ftimu::cli::UsageError("--protocol must be mavlink or native");
    } else
      args.unknown();
  }

  boost::asio::io_context io;
  ftimu::client::Subscriber sub(io, {"127.0.0.1", 0, "", "0.0.0.0"});
  std::vector<std::unique_ptr<ftimu::io::EmuLink>> links;
  std::vector<ftimu::io::ImuFrameEncoder> encoders;
  ftimu::Config config;
  config.daemon.mode = imus == 2 ? ftimu::VoteMode::kDuplex : ftimu::VoteMode::kTriplexUkf;
  config.daemon.sample_rate = rate;
  config.daemon.outputs.front().port = sub.local_port();
  config.daemon.threads.readers.priority = priority;
  config.daemon.threads.voter.priority = priority;
  config.daemon.stats_period = 0;
  for (int i = 0; i < imus; ++i) {
    links.push_back(ftimu::io::EmuLink::pty());
    ftimu::DaemonDeviceConfig d;
    d.path = links.back()->path();
    d.protocol = protocol;
    config.daemon.devices.push_back(d);
    ftimu::io::ImuFrameEncoderOptions o;
    o.protocol = protocol;
    o.compid = static_cast<std::uint8_t>(1 + i);
    encoders.emplace_back(o);
  }
  auto logger =
      std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
  ftimu::io::Daemon daemon(config, logger);
  daemon.start();
  for (int i = 0; i < imus; ++i)
    while (!daemon.link(i).open.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));

  std::vector<Rx> rx;
  rx.reserve(static_cast<std::size_t>(rate * duration * 1.2) + 1000);
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    realtime(priority > 1 ? priority - 1 : 0);
    while (!stop.load()) {
      if (auto r = sub.receive(std::chrono::milliseconds(20))) {
        const std::int64_t now = ftimu::io::monotonic_ns();
        if (r->datagram.status != ftimu::Datagram::SystemStatus::no_valid_output)
          rx.push_back({r->datagram.sample_time_ns, now});
      }
    }
  });

  ftimu::sim::Scenario scenario;
  scenario.rate = rate;
  scenario.imus = imus;
  auto source = ftimu::io::make_flight_source(scenario, true);
  realtime(priority > 0 ? priority + 1 : 0);
  const auto steps = static_cast<std::size_t>(rate * duration);
  std::vector<std::int64_t> last_written(steps);
  std::array<std::uint8_t, ftimu::io::kMaxImuWireFrame> buf{};
  ftimu::io::SourceStep step;
  const std::int64_t period = static_cast<std::int64_t>(1e9 / rate);
  const std::int64_t start = ftimu::io::monotonic_ns() + 50'000'000;
  std::int64_t late = 0;
  for (std::size_t k = 0; k < steps && source->next(step); ++k) {
    const std::int64_t due = start + static_cast<std::int64_t>(k) * period;
    ftimu::io::sleep_until_ns(due);
    late = std::max(late, ftimu::io::monotonic_ns() - due);
    for (int i = 0; i < imus; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const std::size_t n =
          encoders[u].encode(*step.imu[u], static_cast<std::uint64_t>(step.t_ns / 1000), buf);
      links[u]->write({buf.data(), n});
    }
    last_written[k] = ftimu::io::monotonic_ns();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  receiver.join();
  daemon.stop();

  // A datagram belongs to the step whose due time precedes its sample time: the
  // daemon stamps a frame by the board's clock (here: the schedule) plus the least
  // delay of its reads, so within a period after the due time even when the write
  // itself came late.
  std::vector<std::int64_t> due_at(steps);
  for (std::size_t k = 0; k < steps; ++k) due_at[k] = start + static_cast<std::int64_t>(k) * period;
  std::vector<std::int64_t> lat;
  lat.reserve(rx.size());
  std::vector<bool> answered(steps, false);  // a step without any datagram is missing
  std::size_t unmatched = 0;
  for (const Rx& r : rx) {
    auto it = std::upper_bound(due_at.begin(), due_at.end(), r.sample_ns);
    if (it == due_at.begin()) {
      ++unmatched;
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(it - due_at.begin()) - 1;
    answered[k] = true;
    lat.push_back(r.recv_ns - last_written[k]);
  }
  const auto missing =
      static_cast<std::size_t>(std::count(answered.begin(), answered.end(), false));
  std::sort(lat.begin(), lat.end());
  std::printf(
      "ftimu-bench-latency: %d IMUs, %s, %.0f Hz, %.0f s: %zu frames sets written, %zu datagrams "
      "(%zu unmatched), %zu sets without a datagram, writer worst lateness %.1f us\n",
      imus, protocol == ftimu::ImuProtocol::kMavlink ? "MAVLink HIGHRES_IMU" : "native frames",
      rate, duration, steps, rx.size(), unmatched, missing, static_cast<double>(late) * 1e-3);
  std::printf(
      "latency last byte written -> datagram received [us]: p50 %.1f  p99 %.1f  p99.9 %.1f  max "
      "%.1f\n",
      pct(lat, 0.5), pct(lat, 0.99), pct(lat, 0.999),
      lat.empty() ? 0.0 : static_cast<double>(lat.back()) * 1e-3);
  std::printf("daemon: %s\n", daemon.stats_line().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-latency", kUsage, argc, argv, run);
}
