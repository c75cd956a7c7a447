#include "ftimu/io/replay.hpp"

#include <stdexcept>

#include "ftimu/core/attitude_filter.hpp"
#include "ftimu/io/csv.hpp"

namespace ftimu::io {

ReplayMode parse_replay_mode(const std::string& text) {
  if (text == "single") return ReplayMode::kSingle;
  if (text == "duplex") return ReplayMode::kDuplex;
  if (text == "triplex") return ReplayMode::kTriplex;
  if (text == "triplex-ukf") return ReplayMode::kTriplexUkf;
  throw std::invalid_argument("unknown mode '" + text + "' (single, duplex, triplex, triplex-ukf)");
}

ReplayMode default_replay_mode(std::size_t imu_count) {
  return imu_count == 1   ? ReplayMode::kSingle
         : imu_count == 2 ? ReplayMode::kDuplex
                          : ReplayMode::kTriplexUkf;
}

namespace {

const std::vector<std::string> kOutputColumns = {
    "t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r", "faulty",
    // beyond the contract: the filter's own view
    "bx", "by", "bz", "accel_nis", "heading_nis", "mag_use", "attitude_sigma"};

ReplaySummary replay_single(const ReplayOptions& o) {
  ImuLogReader reader(o.imu_paths.front());
  CsvWriter out(o.out_path, kOutputColumns);
  std::unique_ptr<CsvWriter> events;
  if (!o.events_path.empty())
    events = std::make_unique<CsvWriter>(o.events_path, std::vector<std::string>{});
  AttitudeFilter filter(o.config.filter);
  ReplaySummary summary;
  ImuSample s;
  double t = 0.0;
  double row[19];
  char tbuf[32];
  while (reader.next(s, t)) {
    ++summary.rows_in;
    const AttitudeEstimate& e = filter.step(s);
    if (!e.initialized) continue;
    row[0] = t;
    row[1] = e.q.w(), row[2] = e.q.x(), row[3] = e.q.y(), row[4] = e.q.z();
    row[5] = e.euler.x(), row[6] = e.euler.y(), row[7] = e.euler.z();
    row[8] = e.rate.x(), row[9] = e.rate.y(), row[10] = e.rate.z();
    row[11] = 0.0;  // one IMU: nothing to declare faulty against
    row[12] = e.bias.x(), row[13] = e.bias.y(), row[14] = e.bias.z();
    row[15] = e.accel_nis, row[16] = e.heading_nis, row[17] = static_cast<double>(e.mag_use);
    row[18] = e.attitude_sigma;
    // t as in the input (microsecond resolution), the rest to 9 significant digits.
    std::snprintf(tbuf, sizeof tbuf, "%.6f", t);
    std::string line = tbuf;
    char buf[40];
    for (int i = 1; i < 19; ++i) {
      std::snprintf(buf, sizeof buf, i == 11 || i == 17 ? ",%.0f" : ",%.9g", row[i]);
      line += buf;
    }
    out.line(line);
    ++summary.rows_out;
  }
  out.commit();
  if (events) {
    // A single IMU has no automata: the events file exists and is empty (JSON Lines).
    events->commit();
  }
  return summary;
}

}  // namespace

ReplaySummary run_replay(const ReplayOptions& o) {
  if (o.imu_paths.empty() || o.imu_paths.size() > 3)
    throw std::invalid_argument("need 1 to 3 --imu files");
  const std::size_t need = o.mode == ReplayMode::kSingle   ? 1
                           : o.mode == ReplayMode::kDuplex ? 2
                                                           : 3;
  if (o.imu_paths.size() != need)
    throw std::invalid_argument("mode needs " + std::to_string(need) + " --imu file(s), got " +
                                std::to_string(o.imu_paths.size()));
  if (o.mode != ReplayMode::kSingle)
    throw std::invalid_argument(
        "this build replays --mode single only; the fault monitor and voter "
        "(duplex, triplex, triplex-ukf) are not in it yet");
  return replay_single(o);
}

}  // namespace ftimu::io
