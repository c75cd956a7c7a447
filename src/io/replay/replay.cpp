#include "ftimu/io/replay/replay.hpp"

#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/fdir/imu_filter_set.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/formats/number_text.hpp"
#include "ftimu/io/formats/setting_text.hpp"
#include "ftimu/io/replay/prefetched_log.hpp"
#include "ftimu/io/replay/row_writer.hpp"

namespace ftimu::io {

VoteMode parse_replay_mode(const std::string& text) {
  if (const std::optional<VoteMode> mode = choice_value<VoteMode>(text)) return *mode;
  throw std::invalid_argument("unknown mode '" + text + "' (" + choice_list<VoteMode>(", ") + ")");
}

VoteMode default_replay_mode(std::size_t imu_count) {
  return imu_count == 1   ? VoteMode::kSingle
         : imu_count == 2 ? VoteMode::kDuplex
                          : VoteMode::kTriplexUkf;
}

namespace {

// The summary's timeline, fed with each voted sample as the replay computes it: a
// sample's status holds until the next sample's time.
class StatusTimeline {
 public:
  explicit StatusTimeline(ReplaySummary& summary) : s_(summary) {}

  void add(std::int64_t t_ns, OutputStatus status, bool aligning) {
    if (s_.voted == 0) {
      first_ns_ = t_ns;
    } else {
      const std::int64_t dt = t_ns - last_ns_;
      if (last_ == OutputStatus::kDegraded) s_.degraded_ns += dt;
      if (last_ == OutputStatus::kNoValidOutput) s_.no_output_ns += dt;
      if (last_aligning_) s_.aligning_ns += dt;
    }
    last_aligning_ = aligning;
    if (!valid_seen_ && status != OutputStatus::kNoValidOutput) {
      valid_seen_ = true;
      s_.start_ns = t_ns - first_ns_;
    }
    ++s_.voted;
    last_ns_ = t_ns;
    last_ = status;
    s_.span_ns = t_ns - first_ns_;
    if (!valid_seen_) s_.start_ns = s_.span_ns;
  }

  // The time range of the samples read, whichever log they come from.
  void read(std::int64_t t_ns) {
    if (s_.rows_in == 0 || t_ns < s_.first_t_ns) s_.first_t_ns = t_ns;
    if (s_.rows_in == 0 || t_ns > s_.last_t_ns) s_.last_t_ns = t_ns;
    ++s_.rows_in;
  }

 private:
  ReplaySummary& s_;
  std::int64_t first_ns_ = 0;
  std::int64_t last_ns_ = 0;
  OutputStatus last_ = OutputStatus::kNoValidOutput;
  bool last_aligning_ = false;
  bool valid_seen_ = false;
};

const std::vector<std::string> kOutputColumns = {
    "t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r", "faulty",
    // beyond the contract: the filter's own view
    "bx", "by", "bz", "accel_nis", "heading_nis", "mag_use", "attitude_sigma"};

// One row of the single mode's output: t and the columns after it (kOutputColumns).
struct FilterRow {
  std::int64_t t_ns;
  double v[18];
};

void format_filter_row(const FilterRow& r, std::string& line) {
  // t as every mode writes it (format_seconds), the rest to 9 significant digits.
  line += format_seconds(r.t_ns);
  for (int i = 0; i < 18; ++i) {
    line += ',';
    if (i == 10 || i == 16)  // faulty, mag_use
      append_fixed(line, r.v[i], 0);
    else
      append_general(line, r.v[i], 9);
  }
}

ReplaySummary replay_single(const ReplayOptions& o) {
  PrefetchedImuLog reader(o.imu_paths.front());
  CsvWriter out(o.out_path, kOutputColumns);
  std::unique_ptr<CsvWriter> events;
  if (!o.events_path.empty())
    events = std::make_unique<CsvWriter>(o.events_path, std::vector<std::string>{});
  BackgroundRowWriter<FilterRow> rows(out, format_filter_row);
  AttitudeFilter filter(o.config.filter);
  SampleGate gate(o.config.filter.ingress);
  ReplaySummary summary;
  StatusTimeline timeline(summary);
  ImuSample s;
  double t = 0.0;
  while (reader.next(s, t)) {
    timeline.read(s.t_ns);
    if (gate.check(s) != SampleVerdict::kAccepted) continue;  // as in step_frame
    const AttitudeEstimate& e = filter.step(s);
    // One IMU: its filter's output is the output, valid once it has initialised.
    timeline.add(s.t_ns, e.initialized ? OutputStatus::kOk : OutputStatus::kNoValidOutput,
                 e.initialized && !e.aligned);
    if (!e.initialized) continue;
    const Vec3 euler = e.euler();
    rows.push({s.t_ns,
               {e.q.w(), e.q.x(), e.q.y(), e.q.z(), euler.x(), euler.y(), euler.z(), e.rate.x(),
                e.rate.y(), e.rate.z(),
                0.0,  // faulty: one IMU, nothing to declare faulty against
                e.bias.x(), e.bias.y(), e.bias.z(), e.accel_nis, e.heading_nis,
                static_cast<double>(e.mag_use), e.attitude_sigma}});
    ++summary.rows_out;
  }
  rows.finish();
  out.commit();
  if (events) {
    // A single IMU has no automata: the events file exists and is empty (JSON Lines).
    events->commit();
  }
  summary.ingress = {gate.counters()};
  return summary;
}

const std::vector<std::string> kVotedColumns = {
    "t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r", "faulty",
    // beyond the contract: the voter's own view (the wire codes of monitor_state.hpp)
    "status", "source", "accel_state", "gyro_state", "mag_state", "link_state", "reset_counter",
    "d_accel", "d_gyro", "d_mag"};

// One row of the voted modes' output (kVotedColumns): t, the attitude, Euler angles
// and rates, the codes, the three disagreements.
struct VotedRow {
  std::int64_t t_ns;
  double v[10];
  int codes[8];
  double d[3];
};

void format_voted_row(const VotedRow& r, std::string& line) {
  line += format_seconds(r.t_ns);
  for (double x : r.v) {
    line += ',';
    append_general(line, x, 9);
  }
  for (int c : r.codes) {
    line += ',';
    append_integer(line, c);
  }
  for (double x : r.d) {
    line += ',';
    append_general(line, x, 6);
  }
}

std::string event_json(const MonitorEvent& e) {
  char buf[160];
  const std::string t = format_seconds(e.t_ns);
  int len =
      std::snprintf(buf, sizeof buf,
                    "{\"t\": %s, \"sensor\": \"%s\", \"from\": \"%s\", \"to\": \"%s\", \"imu\": %d",
                    t.c_str(), to_string(e.sensor), to_string(e.from), to_string(e.to), e.imu);
  if (e.sensor == Sensor::kLink)
    len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), ", \"unit\": %d",
                         e.unit);
  // The IMUs the automaton has isolated after the transition: a second isolation, or
  // a re-admission that leaves another IMU out, is a fault -> fault line of its own.
  len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), ", \"isolated\": [");
  const char* sep = "";
  for (int i = 0; i < kMaxImus; ++i) {
    if (!e.faulty.contains(i)) continue;
    len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), "%s%d", sep, i + 1);
    sep = ", ";
  }
  len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), "]");
  // Beyond the contract's keys, and only where it applies: lines of the automata's own
  // comparison stay as they were.
  if (e.cause == EventCause::kPreflight)
    len += std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len),
                         ", \"cause\": \"preflight\"");
  std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len), "}");
  return buf;
}

// Duplex and triplex: each IMU's filter steps on its own rows; the frames go
// through the same FramePairer and FaultTolerantVoter as in the daemon. The logs
// are merged by time, so the pairer sees the frames in the order they would have
// arrived; `now` is the newest time read, and the end of the files flushes.
ReplaySummary replay_voted(const ReplayOptions& o) {
  const int n = static_cast<int>(o.imu_paths.size());
  std::vector<std::unique_ptr<PrefetchedImuLog>> readers;
  for (const auto& p : o.imu_paths) readers.push_back(std::make_unique<PrefetchedImuLog>(p));
  CsvWriter out(o.out_path, kVotedColumns);
  std::unique_ptr<CsvWriter> events;
  if (!o.events_path.empty())
    events = std::make_unique<CsvWriter>(o.events_path, std::vector<std::string>{});
  ImuFilterSet filters(n, o.config.filter, o.config.fdir.reconfiguration);
  // The pairing tolerance is in sample periods: each log's own (docs/CONVENTIONS.md), so
  // logs at different rates pair; the pairer then follows each stream's own stamps.
  std::array<double, kMaxImus> periods{};
  for (int i = 0; i < n; ++i) {
    const double period = median_sample_period(o.imu_paths[static_cast<std::size_t>(i)]);
    periods[static_cast<std::size_t>(i)] = period > 0.0 ? period : 1.0;  // < 2 rows: none to pair
  }
  FramePairer pairer(n, o.config.pairing, std::span<const double>(periods.data(), n));
  FaultTolerantVoter voter(n, o.mode, o.config.fdir);
  ReplaySummary summary;
  StatusTimeline timeline(summary);

  std::array<ImuSample, kMaxImus> head{};
  std::array<bool, kMaxImus> have{};
  for (int i = 0; i < n; ++i) {
    double t = 0.0;
    have[static_cast<std::size_t>(i)] =
        readers[static_cast<std::size_t>(i)]->next(head[static_cast<std::size_t>(i)], t);
  }
  BackgroundRowWriter<VotedRow> rows(out, format_voted_row);
  bool started = false;
  auto drain = [&](std::int64_t now) {
    AlignedFrames set;
    while (pairer.pop(now, set)) {
      const VotedAttitude& v = voter.step(set);
      for (const MonitorEvent& e : voter.events()) {
        if (events) events->line(event_json(e));
        if (e.to == MonitorState::kUndecidable)
          ++summary.undecidable;
        else if (e.to == MonitorState::kFault && e.imu != 0 && e.faulty.lowest() == e.imu - 1)
          summary.isolations.push_back(e);
      }
      timeline.add(v.t_ns, v.status, v.aligning);
      started = started || v.status != OutputStatus::kNoValidOutput;
      if (!started) continue;
      rows.push({v.t_ns,
                 {v.q.w(), v.q.x(), v.q.y(), v.q.z(), v.euler.x(), v.euler.y(), v.euler.z(),
                  v.rate.x(), v.rate.y(), v.rate.z()},
                 {v.faulty.bits(), static_cast<int>(v.status), static_cast<int>(v.source),
                  state_code(v.automata[0]), state_code(v.automata[1]), state_code(v.automata[2]),
                  state_code(v.automata[3]), static_cast<int>(v.reset_counter)},
                 {voter.disagreement(Sensor::kAccel), voter.disagreement(Sensor::kGyro),
                  voter.disagreement(Sensor::kMag)}});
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
      if (filters.step(i, head[k], f, &voter.output())) pairer.push(f);
      timeline.read(t);
      double ts = 0.0;
      have[k] = readers[k]->next(head[k], ts);
    }
    drain(t);
  }
  drain(INT64_MAX / 2);  // end of the logs: every waiting set goes out
  rows.finish();
  out.commit();
  if (events) events->commit();
  summary.events_dropped = voter.events_dropped();
  for (int i = 0; i < n; ++i) summary.ingress.push_back(filters.gate(i).counters());
  return summary;
}

}  // namespace

ReplaySummary run_replay(const ReplayOptions& o) {
  if (o.imu_paths.empty() || o.imu_paths.size() > 3)
    throw std::invalid_argument("need 1 to 3 --imu files");
  const auto need = static_cast<std::size_t>(imu_count(o.mode));
  if (o.imu_paths.size() != need)
    throw std::invalid_argument(std::string("mode ") + to_string(o.mode) + " needs " +
                                std::to_string(need) + " --imu file" + (need > 1 ? "s" : "") +
                                ", got " + std::to_string(o.imu_paths.size()));
  ReplaySummary summary = o.mode != VoteMode::kSingle ? replay_voted(o) : replay_single(o);
  summary.mode = o.mode;
  summary.logs = o.imu_paths.size();
  return summary;
}

std::string replay_summary_text(const ReplaySummary& s, const std::string& out_path) {
  char buf[256];
  auto seconds = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-9; };
  std::snprintf(buf, sizeof buf,
                "ftimu-replay: %s, %zu samples in from %zu log%s, %zu rows out to ",
                to_string(s.mode), s.rows_in, s.logs, s.logs == 1 ? "" : "s", s.rows_out);
  std::string text = buf + out_path;
  if (s.rows_in == 0) return text + "; the logs hold no sample.";
  std::snprintf(buf, sizeof buf, "; %.3f s of flight (t %.3f to %.3f s).",
                seconds(s.last_t_ns - s.first_t_ns), seconds(s.first_t_ns), seconds(s.last_t_ns));
  text += buf;
  if (s.mode == VoteMode::kSingle) {
    text += " Single IMU: no automata, nothing to isolate.";
  } else if (s.isolations.empty()) {
    text += " No fault isolated.";
  } else {
    constexpr std::size_t kListed = 8;
    std::snprintf(buf, sizeof buf, " %zu isolation%s:", s.isolations.size(),
                  s.isolations.size() == 1 ? "" : "s");
    text += buf;
    for (std::size_t i = 0; i < s.isolations.size() && i < kListed; ++i) {
      const MonitorEvent& e = s.isolations[i];
      std::snprintf(buf, sizeof buf, "%s %s on IMU %d at %.3f s", i == 0 ? "" : ",",
                    to_string(e.sensor), e.imu, seconds(e.t_ns));
      text += buf;
    }
    if (s.isolations.size() > kListed) {
      std::snprintf(buf, sizeof buf, " and %zu more (the --events file lists them)",
                    s.isolations.size() - kListed);
      text += buf;
    }
    text += ".";
  }
  if (s.undecidable > 0) {
    std::snprintf(buf, sizeof buf, " %zu transition%s to undecidable (a fault, its IMU unknown).",
                  s.undecidable, s.undecidable == 1 ? "" : "s");
    text += buf;
  }
  if (s.events_dropped > 0) {
    std::snprintf(buf, sizeof buf,
                  " %llu transition%s not kept (more in one step than the voter holds): the "
                  "events file lacks them.",
                  static_cast<unsigned long long>(s.events_dropped),
                  s.events_dropped == 1 ? "" : "s");
    text += buf;
  }
  for (std::size_t k = 0; k < s.ingress.size(); ++k) {
    const IngressCounters& c = s.ingress[k];
    if (c.rejected() == 0 && c.mag_dropped == 0) continue;
    std::snprintf(buf, sizeof buf,
                  " Log %zu: %llu sample%s refused by the ingress checks (not finite %llu, out of "
                  "range %llu, gyro step %llu), %llu magnetometer reading%s dropped.",
                  k + 1, static_cast<unsigned long long>(c.rejected()),
                  c.rejected() == 1 ? "" : "s", static_cast<unsigned long long>(c.not_finite),
                  static_cast<unsigned long long>(c.out_of_range),
                  static_cast<unsigned long long>(c.gyro_step),
                  static_cast<unsigned long long>(c.mag_dropped), c.mag_dropped == 1 ? "" : "s");
    text += buf;
  }
  if (s.voted == 0) return text + " No sample voted.";
  if (s.span_ns <= 0) return text + " One voted sample: no share of time to give.";
  const double span = static_cast<double>(s.span_ns);
  std::snprintf(buf, sizeof buf, " Degraded %.1f %% of the time, no valid output %.1f %%",
                100.0 * static_cast<double>(s.degraded_ns) / span,
                100.0 * static_cast<double>(s.no_output_ns) / span);
  text += buf;
  if (s.start_ns > 0) {
    std::snprintf(buf, sizeof buf, " (%.3f s of it at the start, before the first valid output)",
                  seconds(s.start_ns));
    text += buf;
  }
  if (s.aligning_ns > 0) {
    std::snprintf(buf, sizeof buf,
                  ", aligning %.1f %% (the tilt not yet shown right since a start)",
                  100.0 * static_cast<double>(s.aligning_ns) / span);
    text += buf;
  }
  return text + ".";
}

}  // namespace ftimu::io
