#include "ftimu/io/replay/batch_replay.hpp"

#include <chrono>
#include <exception>
#include <filesystem>
#include <map>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/formats/number_text.hpp"
#include "ftimu/io/formats/setting_text.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/io/replay/flight_folders.hpp"

namespace ftimu::io {

namespace fs = std::filesystem;

namespace {

// The logs of one flight folder that a batch replays: the picked IMUs, else all.
std::vector<std::string> picked_logs(const std::string& dir, const std::vector<int>& imus) {
  const std::vector<std::string> logs = flight_imu_logs(dir);
  if (imus.empty()) {
    if (logs.size() > 3)
      throw InputError(dir, 0,
                       "holds " + std::to_string(logs.size()) +
                           " IMU logs, a replay takes 1 to 3: pick them with --imus (e.g. 1,2)");
    return logs;
  }
  std::vector<std::string> picked;
  for (int imu : imus) {
    if (imu < 1 || static_cast<std::size_t>(imu) > logs.size())
      throw InputError(dir, 0, "has no imu" + std::to_string(imu) + ".csv.gz (or .csv) for --imus");
    picked.push_back(logs[static_cast<std::size_t>(imu - 1)]);
  }
  return picked;
}

fs::path last_component(const fs::path& dir) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  return abs.has_filename() ? abs.filename() : abs.parent_path().filename();
}

// A flight's output folder: its path below `root` (the folder given, or the list's
// own folder), else, for a flight outside it or `root` itself, the folder's own name.
// Never absolute, never with "..": outputs stay under --out-dir.
std::string flight_name(const fs::path& dir, const fs::path& root) {
  const fs::path rel = fs::absolute(dir).lexically_normal().lexically_relative(
      fs::absolute(root).lexically_normal());
  if (rel.empty() || rel == "." || *rel.begin() == "..") return last_component(dir).string();
  return rel.string();
}

// RFC 4180: a field with a comma, a quote or a line break goes in quotes, its quotes doubled.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      static const char* hex = "0123456789abcdef";
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

double percent(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

unsigned long long samples_refused(const ReplaySummary& s) {
  unsigned long long n = 0;
  for (const IngressCounters& c : s.ingress) n += c.rejected();
  return n;
}

}  // namespace

std::vector<BatchFlight> find_batch_flights(const std::vector<std::string>& paths,
                                            const std::vector<int>& imus) {
  std::vector<BatchFlight> flights;
  std::map<std::string, std::string> seen;  // name -> the folder that took it
  auto add = [&](const std::string& dir, const std::string& name) {
    const auto [it, fresh] = seen.emplace(name, dir);
    if (!fresh)
      throw InputError(dir, 0,
                       "its output folder '" + name + "' is already that of " + it->second +
                           ": replay them in two batches or under other parent folders");
    flights.push_back({name, picked_logs(dir, imus)});
  };
  for (const std::string& path : paths) {
    if (fs::is_regular_file(path)) {
      const fs::path base = fs::path(path).parent_path();
      for (const std::string& dir : read_flight_list(path)) add(dir, flight_name(dir, base));
      continue;
    }
    for (const std::string& dir : find_flight_folders(path, 1)) add(dir, flight_name(dir, path));
  }
  return flights;
}

std::vector<BatchResult> run_batch(const BatchOptions& o,
                                   const std::function<void(const BatchResult&)>& done) {
  std::vector<BatchResult> results(o.flights.size());
  run_jobs(o.jobs, o.flights.size(), [&](std::size_t k) {
    const BatchFlight& flight = o.flights[k];
    BatchResult& r = results[k];
    r.name = flight.name;
    r.imu_paths = flight.imu_paths;
    r.mode = o.mode.value_or(default_replay_mode(flight.imu_paths.size()));
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const fs::path dir = fs::path(o.out_dir) / flight.name;
      fs::create_directories(dir);
      ReplayOptions ro;
      ro.config = o.config;
      ro.imu_paths = flight.imu_paths;
      ro.out_path = (dir / "attitude.csv").string();
      ro.events_path = (dir / "events.jsonl").string();
      ro.mode = r.mode;
      r.summary = run_replay(ro);
    } catch (const std::exception& e) {
      // One bad flight is its own row of the summary; the batch goes on. Its outputs
      // were never renamed into place: an empty folder is all that is left, and goes.
      r.error = e.what();
      std::error_code ignored;
      if (fs::is_empty(fs::path(o.out_dir) / flight.name, ignored))
        fs::remove(fs::path(o.out_dir) / flight.name, ignored);
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (done) done(r);
  });
  fs::create_directories(o.out_dir);
  CsvWriter csv((fs::path(o.out_dir) / "summary.csv").string(), {});
  csv.line(batch_summary_csv(results));
  CsvWriter jsonl((fs::path(o.out_dir) / "summary.jsonl").string(), {});
  if (!results.empty()) jsonl.line(batch_summary_jsonl(results));
  csv.commit();
  jsonl.commit();
  return results;
}

std::string batch_summary_csv(const std::vector<BatchResult>& results) {
  std::string text =
      "flight,result,mode,logs,rows_in,rows_out,duration_s,isolations,undecidable,"
      "first_isolation_t,first_isolation_sensor,first_isolation_imu,degraded_pct,no_output_pct,"
      "aligning_pct,samples_refused,events_dropped,error";
  for (const BatchResult& r : results) {
    const ReplaySummary& s = r.summary;
    text += '\n';
    text += csv_field(r.name);
    text += r.error.empty() ? ",ok," : ",error,";
    text += to_string(r.mode);
    text += ',';
    append_integer(text, static_cast<long long>(r.imu_paths.size()));
    if (!r.error.empty()) {
      text += ",,,,,,,,,,,,,,";  // the 13 figures, then the error
      text += csv_field(r.error);
      continue;
    }
    for (std::size_t n : {s.rows_in, s.rows_out}) {
      text += ',';
      append_integer(text, static_cast<long long>(n));
    }
    text += ',';
    text += format_seconds(s.last_t_ns - s.first_t_ns);
    text += ',';
    append_integer(text, static_cast<long long>(s.isolations.size()));
    text += ',';
    append_integer(text, static_cast<long long>(s.undecidable));
    if (s.isolations.empty()) {
      text += ",,,";
    } else {
      const MonitorEvent& e = s.isolations.front();
      text += ',';
      text += format_seconds(e.t_ns);
      text += ',';
      text += to_string(e.sensor);
      text += ',';
      append_integer(text, e.imu);
    }
    for (std::int64_t part : {s.degraded_ns, s.no_output_ns, s.aligning_ns}) {
      text += ',';
      append_fixed(text, percent(part, s.span_ns), 2);
    }
    text += ',';
    append_integer(text, static_cast<long long>(samples_refused(s)));
    text += ',';
    append_integer(text, static_cast<long long>(s.events_dropped));
    text += ',';
  }
  return text;
}

std::string batch_summary_jsonl(const std::vector<BatchResult>& results) {
  std::string text;
  for (const BatchResult& r : results) {
    const ReplaySummary& s = r.summary;
    if (!text.empty()) text += '\n';
    text += "{\"flight\": " + json_string(r.name);
    text += r.error.empty() ? ", \"result\": \"ok\"" : ", \"result\": \"error\"";
    text += ", \"mode\": \"";
    text += to_string(r.mode);
    text += "\", \"imus\": [";
    for (std::size_t i = 0; i < r.imu_paths.size(); ++i)
      text += (i > 0 ? ", " : "") + json_string(r.imu_paths[i]);
    text += ']';
    if (!r.error.empty()) {
      text += ", \"error\": " + json_string(r.error) + '}';
      continue;
    }
    text += ", \"rows_in\": ";
    append_integer(text, static_cast<long long>(s.rows_in));
    text += ", \"rows_out\": ";
    append_integer(text, static_cast<long long>(s.rows_out));
    text += ", \"duration_s\": ";
    text += format_seconds(s.last_t_ns - s.first_t_ns);
    text += ", \"degraded_pct\": ";
    append_fixed(text, percent(s.degraded_ns, s.span_ns), 2);
    text += ", \"no_output_pct\": ";
    append_fixed(text, percent(s.no_output_ns, s.span_ns), 2);
    text += ", \"aligning_pct\": ";
    append_fixed(text, percent(s.aligning_ns, s.span_ns), 2);
    text += ", \"undecidable\": ";
    append_integer(text, static_cast<long long>(s.undecidable));
    text += ", \"isolations\": [";
    for (std::size_t i = 0; i < s.isolations.size(); ++i) {
      const MonitorEvent& e = s.isolations[i];
      text += i > 0 ? ", {\"t\": " : "{\"t\": ";
      text += format_seconds(e.t_ns);
      text += ", \"sensor\": \"";
      text += to_string(e.sensor);
      text += "\", \"imu\": ";
      append_integer(text, e.imu);
      text += '}';
    }
    text += "], \"samples_refused\": ";
    append_integer(text, static_cast<long long>(samples_refused(s)));
    text += ", \"events_dropped\": ";
    append_integer(text, static_cast<long long>(s.events_dropped));
    text += '}';
  }
  return text;
}

}  // namespace ftimu::io
