#include "ftimu/io/replay.hpp"

#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "ftimu/core/attitude_filter.hpp"
#include "ftimu/core/voter.hpp"
#include "ftimu/io/csv.hpp"

namespace ftimu::io {

namespace {

struct ModeName {
  ReplayMode mode;
  const char* name;
};
constexpr ModeName kModeNames[] = {{ReplayMode::kSingle, "single"},
                                   {ReplayMode::kDuplex, "duplex"},
                                   {ReplayMode::kTriplex, "triplex"},
                                   {ReplayMode::kTriplexUkf, "triplex-ukf"}};

}  // namespace

ReplayMode parse_replay_mode(const std::string& text) {
  for (const ModeName& m : kModeNames)
    if (text == m.name) return m.mode;
  throw std::invalid_argument("unknown mode '" + text + "' (single, duplex, triplex, triplex-ukf)");
}

const char* replay_mode_name(ReplayMode mode) {
  for (const ModeName& m : kModeNames)
    if (mode == m.mode) return m.name;
  return "?";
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
  while (reader.next(s, t)) {
    ++summary.rows_in;
    const AttitudeEstimate& e = filter.step(s);
    if (!e.initialized) continue;
    row[1] = e.q.w(), row[2] = e.q.x(), row[3] = e.q.y(), row[4] = e.q.z();
    const Vec3 euler = e.euler();
    row[5] = euler.x(), row[6] = euler.y(), row[7] = euler.z();
    row[8] = e.rate.x(), row[9] = e.rate.y(), row[10] = e.rate.z();
    row[11] = 0.0;  // one IMU: nothing to declare faulty against
    row[12] = e.bias.x(), row[13] = e.bias.y(), row[14] = e.bias.z();
    row[15] = e.accel_nis, row[16] = e.heading_nis, row[17] = static_cast<double>(e.mag_use);
    row[18] = e.attitude_sigma;
    // t as every mode writes it (format_seconds), the rest to 9 significant digits.
    std::string line = format_seconds(s.t_ns);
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

const std::vector<std::string> kVotedColumns = {
    "t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r", "faulty",
    // beyond the contract: the voter's own view (numeric codes of fdir_types.hpp)
    "status", "source", "accel_state", "gyro_state", "mag_state", "link_state", "reset_counter",
    "d_accel", "d_gyro", "d_mag"};

const char* sensor_name(Sensor s) {
  switch (s) {
    case Sensor::kAccel:
      return "accel";
    case Sensor::kGyro:
      return "gyro";
    case Sensor::kMag:
      return "mag";
    case Sensor::kLink:
      return "link";
  }
  return "?";
}

const char* state_name(MonitorState s) {
  switch (s) {
    case MonitorState::kNormal:
      return "normal";
    case MonitorState::kAlert:
      return "alert";
    case MonitorState::kUndecidable:
      return "undecidable";
    default:
      return "fault";
  }
}

std::string event_json(const MonitorEvent& e) {
  char buf[160];
  const std::string t = format_seconds(e.t_ns);
  int len =
      std::snprintf(buf, sizeof buf,
                    "{\"t\": %s, \"sensor\": \"%s\", \"from\": \"%s\", \"to\": \"%s\", \"imu\": %d",
                    t.c_str(), sensor_name(e.sensor), state_name(e.from), state_name(e.to), e.imu);
  if (e.sensor == Sensor::kLink)
    len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), ", \"unit\": %d",
                         e.unit);
  std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), "}");
  return buf;
}

VoteMode vote_mode(ReplayMode m) {
  switch (m) {
    case ReplayMode::kSingle:
      return VoteMode::kSingle;
    case ReplayMode::kDuplex:
      return VoteMode::kDuplex;
    case ReplayMode::kTriplex:
      return VoteMode::kTriplex;
    case ReplayMode::kTriplexUkf:
      return VoteMode::kTriplexUkf;
  }
  return VoteMode::kDuplex;
}

// Duplex and triplex: each IMU's filter steps on its own rows; the frames go
// through the same FramePairer and FaultTolerantVoter as in the daemon. The logs
// are merged by time, so the pairer sees the frames in the order they would have
// arrived; `now` is the newest time read, and the end of the files flushes.
ReplaySummary replay_voted(const ReplayOptions& o) {
  const int n = static_cast<int>(o.imu_paths.size());
  std::vector<std::unique_ptr<ImuLogReader>> readers;
  for (const auto& p : o.imu_paths) readers.push_back(std::make_unique<ImuLogReader>(p));
  CsvWriter out(o.out_path, kVotedColumns);
  std::unique_ptr<CsvWriter> events;
  if (!o.events_path.empty())
    events = std::make_unique<CsvWriter>(o.events_path, std::vector<std::string>{});
  std::vector<AttitudeFilter> filters(static_cast<std::size_t>(n), AttitudeFilter(o.config.filter));
  // The pairing tolerance is in sample periods: the logs' own (CONVENTIONS.md).
  const double period = median_sample_period(o.imu_paths.front());
  FramePairer pairer(n, o.config.pairing, period > 0.0 ? period : 1.0);  // < 2 rows: none to pair
  FaultTolerantVoter voter(n, vote_mode(o.mode), o.config.fdir);
  ReplaySummary summary;

  std::array<ImuSample, kMaxImus> head{};
  std::array<bool, kMaxImus> have{};
  for (int i = 0; i < n; ++i) {
    double t = 0.0;
    have[static_cast<std::size_t>(i)] =
        readers[static_cast<std::size_t>(i)]->next(head[static_cast<std::size_t>(i)], t);
  }
  bool started = false;
  char buf[48];
  auto drain = [&](std::int64_t now) {
    AlignedFrames set;
    while (pairer.pop(now, set)) {
      const VotedAttitude& v = voter.step(set);
      if (events)
        for (const MonitorEvent& e : voter.events()) events->line(event_json(e));
      started = started || v.status != OutputStatus::kNoValidOutput;
      if (!started) continue;
      std::string line = format_seconds(v.t_ns);
      const double vals[] = {v.q.w(),     v.q.x(),     v.q.y(),    v.q.z(),    v.euler.x(),
                             v.euler.y(), v.euler.z(), v.rate.x(), v.rate.y(), v.rate.z()};
      for (double x : vals) {
        std::snprintf(buf, sizeof buf, ",%.9g", x);
        line += buf;
      }
      const int codes[] = {v.faulty_mask,
                           static_cast<int>(v.status),
                           static_cast<int>(v.source),
                           static_cast<int>(v.states[0]),
                           static_cast<int>(v.states[1]),
                           static_cast<int>(v.states[2]),
                           static_cast<int>(v.states[3]),
                           static_cast<int>(v.reset_counter)};
      for (int c : codes) {
        std::snprintf(buf, sizeof buf, ",%d", c);
        line += buf;
      }
      for (Sensor s : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag}) {
        std::snprintf(buf, sizeof buf, ",%.6g", voter.disagreement(s));
        line += buf;
      }
      out.line(line);
      ++summary.rows_out;
    }
  };
  for (;;) {
    std::int64_t t = INT64_MAX;
    for (int i = 0; i < n; ++i)
      if (have[static_cast<std::size_t>(i)])
        t = std::min(t, head[static_cast<std::size_t>(i)].t_ns);
    if (t == INT64_MAX) break;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!have[k] || head[k].t_ns != t) continue;
      ImuFrame f;
      f.imu = static_cast<std::uint8_t>(i);
      step_frame(filters[k], head[k], f);
      pairer.push(f);
      ++summary.rows_in;
      double ts = 0.0;
      have[k] = readers[k]->next(head[k], ts);
    }
    drain(t);
  }
  drain(INT64_MAX / 2);  // end of the logs: every waiting set goes out
  out.commit();
  if (events) events->commit();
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
    throw std::invalid_argument(std::string("mode ") + replay_mode_name(o.mode) + " needs " +
                                std::to_string(need) + " --imu file" + (need > 1 ? "s" : "") +
                                ", got " + std::to_string(o.imu_paths.size()));
  if (o.mode != ReplayMode::kSingle) return replay_voted(o);
  return replay_single(o);
}

}  // namespace ftimu::io
