// ftimu-bench-fdir: the FDIR benchmark of docs/FDIR.md. Simulated flights of the
// paper's profile (ftimu_sim), 200 Hz, three IMUs per flight: the duplex voter sees
// IMUs 1-2, triplex and triplex-ukf all three, all on the same samples. Every row
// of the paper's Tables I and II, 20 flights each with the fault time spread over
// the flight (manoeuvres included) and the faulty IMU alternating; double faults
// (IMUs 1 and 2 at once, the same fault) for the triplex voters; fault-free flights
// of every profile; the real recordings of tests/data (single and a duplex
// against a simulated second unit). Writes a markdown report and figure data.
//
//   ftimu-bench-fdir [--report docs/fdir_results.md] [--figures DIR] [--flights 20]
//                    [--clean 100] [--double 10] [--seed 1000] [--data tests/data]
//                    [--threads 2] [--config config/ftimu.yaml]
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/sim/paper_faults.hpp"
#include "ftimu/sim/recorded_unit.hpp"
#include "ftimu/sim/rng.hpp"
#include "pipeline.hpp"

using namespace ftimu;
using bench::kModes;

namespace {

using Row = sim::PaperFaultRow;
const std::span<const Row> kRows = sim::paper_fault_rows();
const char* kAngles[3] = {"φ", "θ", "ψ"};

// The units' clocks (--rates, --offsets, --jitter; sim ClockParams): by default every
// unit at 200 Hz, in phase, exact stamps, as the paper's tables.
struct Clocks {
  std::array<int, 3> rate{200, 200, 200};  // Hz
  Vec3 offset = Vec3::Zero();              // s
  double jitter = 0.0;                     // s rms
  bool mixed() const { return rate[0] != rate[1] || rate[1] != rate[2]; }
};
Clocks g_clocks;

sim::Scenario scenario(sim::ProfileKind kind, std::uint64_t seed) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 3;
  s.rate = 200.0;
  s.profile.kind = kind;
  if (g_clocks.mixed() || !g_clocks.offset.isZero() || g_clocks.jitter > 0.0) {
    // The flight steps at the least common multiple of the rates; each unit samples on
    // its own (docs/SIMULATOR.md, "Clocks").
    s.rate = static_cast<double>(
        std::lcm(std::lcm(g_clocks.rate[0], g_clocks.rate[1]), g_clocks.rate[2]));
    for (int u = 0; u < 3; ++u) {
      s.clock.rate[u] = g_clocks.rate[static_cast<std::size_t>(u)];
      s.clock.jitter[u] = g_clocks.jitter;
    }
    s.clock.offset = g_clocks.offset;
  }
  return sim::resolve(s);
}

// "A,B,C" (one value repeats for all three units).
std::array<double, 3> three_numbers(const std::string& text, const char* option) {
  std::array<double, 3> v{};
  std::size_t n = 0, pos = 0;
  while (n < 3 && pos <= text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    char* stop = nullptr;
    const std::string item = text.substr(pos, end - pos);
    v[n++] = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0')
      throw std::invalid_argument(std::string(option) + ": '" + text + "' is not A,B,C");
    pos = end + 1;
  }
  if (n == 1) v[1] = v[2] = v[0];
  if (n != 1 && n != 3)
    throw std::invalid_argument(std::string(option) + ": '" + text + "' needs 1 or 3 values");
  return v;
}

// The widened fault-free flights (aggressive and hover profiles): each unit placed at its
// own point of the airframe, uniform within ±kLayoutSpread per axis from the centre of
// mass (the ANSFL Phantom's DOTs sit 0.10 m apart, a flight controller's IMUs
// centimetres; sim layout, docs/SIMULATOR.md). The paper profile's flights keep every
// unit at the centre: they are the references of the fault rows, as the paper flew.
constexpr double kLayoutSpread = 0.12;  // m
constexpr std::uint64_t kStreamLayout = 0x300;
void draw_layout(sim::Scenario& s) {
  sim::Rng rng(sim::mix_seed(s.seed, kStreamLayout));
  for (int u = 0; u < s.imus; ++u)
    for (int a = 0; a < 3; ++a)
      s.layout.position[static_cast<std::size_t>(u)][a] =
          rng.uniform(-kLayoutSpread, kLayoutSpread);
}

// Fault times spread over the paper profile's 40 s in the air, manoeuvres (5-11, 15-21,
// 25-33 s after take-off) included; the flight stands on the ground before (ground_time).
const double kTakeOff = scenario(sim::ProfileKind::paper, 1).profile.ground_time;
double fault_time(int k, int n) {
  return kTakeOff + (n <= 1 ? 10.0 : 6.0 + 28.0 * k / (n - 1));
}

// Runs `jobs` on `threads` threads (io::run_jobs), with a progress bar on stderr.
void run_parallel(std::vector<std::function<void()>>& jobs, int threads, const char* what) {
  std::atomic<std::size_t> done{0};
  std::mutex m;
  const bool tty = isatty(2);
  io::run_jobs(threads, jobs.size(), [&](std::size_t i) {
    jobs[i]();
    const std::size_t d = done.fetch_add(1) + 1;
    std::lock_guard<std::mutex> lock(m);
    if (tty || d == jobs.size() || d % 50 == 0) {
      const int w = 40, fill = static_cast<int>(w * d / jobs.size());
      std::fprintf(stderr, "\r%-12s [%s%s] %zu/%zu", what,
                   std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(w - fill), '.').c_str(), d, jobs.size());
      if (!tty) std::fputc('\n', stderr);
    }
  });
  if (tty) std::fputc('\n', stderr);
}

struct Agg {  // one mode over the flights of one row
  int n = 0, detected = 0, isolated = 0, wrong = 0, undecidable = 0;
  double td_sum = 0.0, td_max = 0.0, e_sum = 0.0, e_max = 0.0, err_max = 0.0, ideal_sum = 0.0;
  std::array<int, 3> axis{};
  void add(const bench::ModeResult& r) {
    ++n;
    detected += r.alerted && (r.t_isolated >= 0.0 || r.undecidable);
    const bool ok = r.t_isolated >= 0.0 && !r.wrong && !r.early;
    isolated += ok;
    wrong += r.wrong;
    undecidable += r.undecidable;
    if (ok) td_sum += r.t_isolated, td_max = std::max(td_max, r.t_isolated);
    e_sum += r.e_max;
    ideal_sum += r.e_ideal;
    if (r.e_max >= e_max) e_max = r.e_max;
    ++axis[static_cast<std::size_t>(r.e_axis)];
    err_max = std::max(err_max, r.err_max);
  }
  double td_mean() const { return isolated ? td_sum / isolated : NAN; }
  double e_mean() const { return n ? e_sum / n : NAN; }
  double ideal_mean() const { return n ? ideal_sum / n : NAN; }
  const char* angle() const {
    int best = 0;
    for (int a = 1; a < 3; ++a)
      if (axis[static_cast<std::size_t>(a)] > axis[static_cast<std::size_t>(best)]) best = a;
    return kAngles[best];
  }
};

struct RealResult {
  std::string name;
  std::size_t rows = 0;
  int single_alarms = 0, duplex_alarms = 0, duplex_alerts = 0;
  std::string first;  // the first alarm: sensor, state, time
};

RealResult run_recording(const std::string& dir, const std::string& name, const Config& config) {
  RealResult out;
  out.name = name;
  std::vector<double> t;
  const std::vector<ImuSample> rec = io::read_imu_log(dir + "/imu1.csv.gz", &t);
  out.rows = rec.size();
  if (rec.size() < 2) return out;
  std::vector<double> dts;
  for (std::size_t i = 1; i < t.size(); ++i) dts.push_back(t[i] - t[i - 1]);
  std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
  const double rate = 1.0 / dts[dts.size() / 2];
  double field = 0.0;
  for (const ImuSample& s : rec)
    if (s.mag_valid && s.mag.allFinite()) {
      field = s.mag.norm();
      break;
    }
  sim::RecordedUnit copy(sim::ImuParams{}, rate, field > 0.0 ? field : 1.0, 7);
  AttitudeFilter f1(config.filter), f2(config.filter), fs(config.filter);
  SampleGate g1(config.filter.ingress), g2(config.filter.ingress);
  FramePairer pairer(2, config.pairing, 1.0 / rate);
  FaultTolerantVoter duplex(2, VoteMode::kDuplex, config.fdir);
  FaultTolerantVoter single(1, VoteMode::kSingle, config.fdir);
  bool dup_alarm = false, single_alarm = false;
  for (const ImuSample& s : rec) {
    ImuFrame a, b;
    a.imu = 0;
    b.imu = 1;
    const bool have_a = step_frame(g1, f1, s, a);
    const bool have_b = step_frame(g2, f2, copy.apply(s), b);
    if (!have_a) continue;  // the ingress checks refused the recording's sample
    ImuFrame c = a;
    c.estimate = fs.step(s);
    AlignedFrames one;
    one.t_ns = s.t_ns;
    one.frame[0] = &c;
    const VotedAttitude& vs = single.step(one);
    single_alarm = single_alarm || vs.faulty.bits() != 0;
    pairer.push(a);
    if (have_b) pairer.push(b);
    AlignedFrames set;
    while (pairer.pop(s.t_ns, set)) {
      const VotedAttitude& v = duplex.step(set);
      for (const MonitorEvent& e : duplex.events()) {
        if (std::getenv("FTIMU_FDIR_TRACE"))
          std::fprintf(
              stderr, "%s %.3f %s %d->%d imu %d d=%.4f s=[%.4f %.4f] |w|=%.3f |f|=%.3f\n",
              name.c_str(), ns_to_seconds(e.t_ns), to_string(e.sensor), static_cast<int>(e.from),
              static_cast<int>(e.to), e.imu,
              duplex.disagreement(e.sensor == Sensor::kLink ? Sensor::kGyro : e.sensor),
              duplex.isolation_statistic(e.sensor == Sensor::kLink ? Sensor::kGyro : e.sensor, 0),
              duplex.isolation_statistic(e.sensor == Sensor::kLink ? Sensor::kGyro : e.sensor, 1),
              a.sample.gyro.norm(), a.sample.accel.norm());
        if (e.from == MonitorState::kNormal && e.to == MonitorState::kAlert) ++out.duplex_alerts;
        if (e.to != MonitorState::kNormal && e.to != MonitorState::kAlert && out.first.empty()) {
          char desc[96];
          std::snprintf(desc, sizeof desc, "%s %s imu %d at %.2f s", to_string(e.sensor),
                        to_string(e.to), e.imu, ns_to_seconds(e.t_ns));
          out.first = desc;
        }
      }
      bool und = false;
      for (const AutomatonReport& r : v.automata)
        und = und || r.state == MonitorState::kUndecidable;
      dup_alarm = dup_alarm || v.faulty.bits() != 0 || und;
    }
  }
  out.single_alarms = single_alarm;
  out.duplex_alarms = dup_alarm;
  return out;
}

constexpr const char* kUsage =
    "usage: ftimu-bench-fdir [--report FILE] [--figures DIR] [--flights N] [--clean N]\n"
    "                        [--double N] [--seed N] [--data DIR] [--threads N] [--config FILE]\n"
    "  --report FILE  markdown report (default docs/fdir_results.md)\n"
    "  --figures DIR  where the traces of Figures 2-7 are written (default: none)\n"
    "  --flights N    flights per fault row (default 20)\n"
    "  --clean N      fault-free flights per profile (default 100)\n"
    "  --double N     double-fault flights per row (default 10)\n"
    "  --seed N       first seed (default 1000)\n"
    "  --data DIR     the real recordings (default: the repository's tests/data, or\n"
    "                 $FTIMU_DATA_DIR when set)\n"
    "  --threads N    worker threads (default 2)\n"
    "  --config FILE  an ftimu.yaml whose filter, pairing and fdir are used (default built-in)\n"
    "  --rates A,B,C  each unit's sample rate, Hz (default 200,200,200): IMUs at different\n"
    "                 rates; the flight steps at their least common multiple (<= 10 kHz)\n"
    "  --offsets A,B,C  each unit's stamp offset, s (>= 0; default 0)\n"
    "  --jitter S     every unit's stamp jitter, s rms (default 0)\n";

std::string fmt(const char* f, double v) {
  char buf[64];
  if (std::isnan(v)) return "–";
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

int run(ftimu::cli::Args& args) {
  std::string report = "docs/fdir_results.md", figures, data = ftimu::io::default_data_dir(),
              config_path;
  int flights = 20, clean = 100, doubles = 10, threads = 2;
  std::uint64_t seed0 = 1000;
  while (args.next()) {
    if (args.is("--report"))
      report = args.value();
    else if (args.is("--figures"))
      figures = args.value();
    else if (args.is("--flights"))
      flights = static_cast<int>(args.integer(1, 10000));
    else if (args.is("--clean"))
      clean = static_cast<int>(args.integer(0, 100000));
    else if (args.is("--double"))
      doubles = static_cast<int>(args.integer(0, 10000));
    else if (args.is("--seed"))
      seed0 = static_cast<std::uint64_t>(args.integer(0, 1'000'000'000'000LL));
    else if (args.is("--data"))
      data = args.value();
    else if (args.is("--threads"))
      threads = static_cast<int>(args.integer(1, 1024));
    else if (args.is("--config"))
      config_path = args.value();
    else if (args.is("--rates")) {
      const auto r = three_numbers(args.value(), "--rates");
      for (std::size_t u = 0; u < 3; ++u) {
        if (!(r[u] >= 1.0 && r[u] <= 10000.0) || r[u] != std::round(r[u]))
          throw std::invalid_argument("--rates: whole Hz in [1, 10000]");
        g_clocks.rate[u] = static_cast<int>(r[u]);
      }
    } else if (args.is("--offsets")) {
      const auto o = three_numbers(args.value(), "--offsets");
      g_clocks.offset = Vec3(o[0], o[1], o[2]);
    } else if (args.is("--jitter")) {
      g_clocks.jitter = args.number(0.0, 0.01);
    } else
      args.unknown();
  }
  Config config;
  if (!config_path.empty()) config = io::load_config(config_path);
  const auto t_start = std::chrono::steady_clock::now();

  // Phase 1: fault-free flights. The first `flights` of the paper profile are the
  // references of the fault rows (same seeds), the rest count as fault-free only.
  const sim::ProfileKind profiles[3] = {sim::ProfileKind::paper, sim::ProfileKind::aggressive,
                                        sim::ProfileKind::hover};
  const int n_ref = std::max(flights, doubles);
  std::vector<bench::Reference> refs(static_cast<std::size_t>(n_ref));
  std::vector<std::array<bench::RunResult, 3>> clean_res(
      static_cast<std::size_t>(std::max(clean, n_ref)));
  std::vector<std::function<void()>> jobs;
  for (int p = 0; p < 3; ++p)
    for (int k = 0; k < std::max(clean, p == 0 ? n_ref : 0); ++k)
      jobs.push_back([&, p, k] {
        bench::RunSpec spec;
        // Fault-free seeds: the references' seeds for the paper profile, then others.
        spec.scenario =
            scenario(profiles[p], (p == 0 ? seed0 : seed0 + 100000u * static_cast<unsigned>(p)) +
                                      static_cast<std::uint64_t>(k));
        if (p > 0) draw_layout(spec.scenario);
        clean_res[static_cast<std::size_t>(k)][static_cast<std::size_t>(p)] = bench::run_flight(
            spec, config, nullptr,
            p == 0 && k < n_ref ? &refs[static_cast<std::size_t>(k)] : nullptr, nullptr);
      });
  // The ideal isolation of each single-fault flight: fault-free, the IMU that the fault
  // rows make faulty (the same for every row) withheld from the fault time on.
  std::vector<bench::Reference> ideal(static_cast<std::size_t>(flights));
  for (int k = 0; k < flights; ++k)
    jobs.push_back([&, k] {
      bench::RunSpec spec;
      spec.scenario = scenario(sim::ProfileKind::paper, seed0 + static_cast<std::uint64_t>(k));
      spec.t_fault = fault_time(k, flights);
      spec.withhold_imu = k % 2;
      bench::run_flight(spec, config, nullptr, &ideal[static_cast<std::size_t>(k)], nullptr);
    });
  run_parallel(jobs, threads, "fault-free");

  // Phase 2: single faults (every row, `flights` flights) and double faults.
  std::vector<std::vector<bench::RunResult>> single(
      kRows.size(), std::vector<bench::RunResult>(static_cast<std::size_t>(flights)));
  std::vector<std::vector<bench::RunResult>> dbl(
      kRows.size(), std::vector<bench::RunResult>(static_cast<std::size_t>(doubles)));
  jobs.clear();
  for (std::size_t r = 0; r < kRows.size(); ++r) {
    for (int k = 0; k < flights; ++k)
      jobs.push_back([&, r, k] {
        bench::RunSpec spec;
        spec.scenario = scenario(sim::ProfileKind::paper, seed0 + static_cast<std::uint64_t>(k));
        spec.t_fault = fault_time(k, flights);
        const int imu = 1 + k % 2;
        spec.faulty_mask = static_cast<std::uint8_t>(1u << (imu - 1));
        spec.scenario.faults.push_back(sim::paper_fault(kRows[r], imu, spec.t_fault));
        single[r][static_cast<std::size_t>(k)] =
            bench::run_flight(spec, config, &refs[static_cast<std::size_t>(k)], nullptr, nullptr,
                              &ideal[static_cast<std::size_t>(k)]);
      });
    for (int k = 0; k < doubles; ++k)
      jobs.push_back([&, r, k] {
        bench::RunSpec spec;
        spec.scenario = scenario(sim::ProfileKind::paper, seed0 + static_cast<std::uint64_t>(k));
        spec.t_fault = fault_time(k, doubles);
        spec.faulty_mask = 0x3;
        spec.scenario.faults.push_back(sim::paper_fault(kRows[r], 1, spec.t_fault));
        spec.scenario.faults.push_back(sim::paper_fault(kRows[r], 2, spec.t_fault));
        dbl[r][static_cast<std::size_t>(k)] =
            bench::run_flight(spec, config, &refs[static_cast<std::size_t>(k)], nullptr, nullptr);
      });
  }
  // The figures of the paper (Figs. 2-7): fault, angle, fault time.
  struct Fig {
    int row;
    int angle;
    double t;
    const char* name;
  };
  const Fig figs[6] = {{0, 1, 10.0, "fig2_bias_ax_theta"}, {16, 0, 15.0, "fig3_drift_p_phi"},
                       {26, 2, 21.0, "fig4_drift_r_psi"},  {33, 2, 10.0, "fig5_zero_mx_psi"},
                       {36, 2, 12.0, "fig6_drift_my_psi"}, {43, 2, 26.0, "fig7_zero_mz_psi"}};
  std::vector<bench::Trace> traces(6);
  if (!figures.empty()) {
    std::filesystem::create_directories(figures);
    for (int f = 0; f < 6; ++f)
      jobs.push_back([&, f] {
        bench::RunSpec spec;
        spec.scenario = scenario(sim::ProfileKind::paper, seed0 + 500);
        spec.t_fault = kTakeOff + figs[f].t;
        spec.faulty_mask = 0x2;
        spec.trace_angle = figs[f].angle;
        spec.scenario.faults.push_back(
            sim::paper_fault(kRows[static_cast<std::size_t>(figs[f].row)], 2, spec.t_fault));
        bench::run_flight(spec, config, nullptr, nullptr, &traces[static_cast<std::size_t>(f)]);
      });
  }
  run_parallel(jobs, threads, "faults");

  std::vector<RealResult> real;
  const char* recordings[] = {"broad/02_undisturbed_slow_rotation_B",
                              "broad/07_undisturbed_fast_rotation_B",
                              "broad/16_undisturbed_fast_translation_B",
                              "broad/24_disturbed_tapping_A",
                              "broad/27_disturbed_phone_vibration_B",
                              "broad/31_disturbed_stationary_magnet_D",
                              "px4-auav-x21"};
  for (const char* r : recordings) {
    const std::string dir = data + "/" + r;
    if (std::filesystem::exists(dir + "/imu1.csv.gz"))
      real.push_back(run_recording(dir, r, config));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  if (!figures.empty())
    for (int f = 0; f < 6; ++f) {
      io::CsvWriter w(figures + "/" + figs[f].name + ".csv", {"t", "healthy", "faulty", "voted"});
      const bench::Trace& tr = traces[static_cast<std::size_t>(f)];
      for (std::size_t i = 0; i < tr.t.size(); ++i) {
        const double v[4] = {tr.t[i], tr.healthy[i], tr.faulty[i], tr.voted[i]};
        w.row(v, 4);
      }
      w.commit();
    }

  // ---- report ----
  std::string md;
  char line[1024];
  auto add = [&](const char* s) { md += s; };
  std::snprintf(
      line, sizeof line,
      "<!-- generated by ftimu-bench-fdir --flights %d --clean %d --double %d --seed %llu -->\n\n"
      "Run time: %.0f s on %d threads.\n\n",
      flights, clean, doubles, static_cast<unsigned long long>(seed0), seconds, threads);
  add(line);
  add("### Duplex: single faults (Tables I and II)\n\n"
      "t_d: fault time to isolation of the faulty IMU (mean / max over the correctly isolated "
      "flights). "
      "e_max: largest Euler-angle displacement of the voted attitude against the same flight "
      "without "
      "the fault (mean over flights / max; the angle where it occurs most often). err: largest "
      "angle "
      "of the voted attitude to truth after the fault. det / iso: flights detected / isolated on "
      "the right IMU. e_ideal: as e_max, but against the same flight without the fault and "
      "with the faulty IMU isolated ideally (its frames withheld from the fault time on), so "
      "that the two healthy units' own difference, which any isolation shows, is left out "
      "(mean over flights).\n\n"
      "| sensor | fault | paper t_d | t_d mean | t_d max | paper e_max | e_max mean | e_max max | "
      "e_ideal mean | err max | det | iso | meets paper |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  int meets = 0, full = 0, meets_ideal = 0;
  std::vector<std::array<Agg, kModes>> aggs(kRows.size());
  for (std::size_t r = 0; r < kRows.size(); ++r) {
    for (const auto& rr : single[r])
      for (int m = 0; m < kModes; ++m)
        aggs[r][static_cast<std::size_t>(m)].add(rr.mode[static_cast<std::size_t>(m)]);
    const Row& row = kRows[r];
    const Agg& a = aggs[r][0];
    const bool ok_td = a.isolated > 0 && a.td_mean() <= row.paper_td;
    const bool ok_e = a.e_mean() <= row.paper_emax;
    meets += ok_td && ok_e;
    meets_ideal += ok_td && a.ideal_mean() <= row.paper_emax;
    full += a.isolated == a.n && a.detected == a.n;
    std::snprintf(
        line, sizeof line,
        "| %s | %s %s | %.3f | %s | %s | %.3f (%s) | %s (%s) | %s | %s | %s | %d/%d | %d/%d | %s "
        "|\n",
        row.symbol, row.label, row.value != 0.0 ? fmt("%g", row.value).c_str() : "", row.paper_td,
        fmt("%.3f", a.td_mean()).c_str(), fmt("%.3f", a.td_max).c_str(), row.paper_emax,
        row.paper_angle, fmt("%.3f", a.e_mean()).c_str(), a.angle(), fmt("%.3f", a.e_max).c_str(),
        fmt("%.3f", a.ideal_mean()).c_str(), fmt("%.3f", a.err_max).c_str(), a.detected, a.n,
        a.isolated, a.n,
        ok_td && ok_e ? "yes" : (ok_td ? "t_d only" : (ok_e ? "e_max only" : "no")));
    add(line);
  }
  std::snprintf(line, sizeof line,
                "\nRows meeting the paper (mean t_d and mean e_max no worse): **%d of %zu**; rows "
                "with every flight detected and isolated: **%d of %zu**. With e_ideal in place "
                "of e_max: **%d of %zu**.\n\n",
                meets, kRows.size(), full, kRows.size(), meets_ideal, kRows.size());
  add(line);

  add("### Triplex and triplex-ukf: single faults\n\n"
      "| sensor | fault | triplex det | triplex iso | triplex t_d | triplex e_max | triplex-ukf "
      "det | triplex-ukf iso | triplex-ukf t_d | triplex-ukf e_max |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (std::size_t r = 0; r < kRows.size(); ++r) {
    const Agg& t = aggs[r][1];
    const Agg& u = aggs[r][2];
    std::snprintf(
        line, sizeof line, "| %s | %s | %d/%d | %d/%d | %s | %s | %d/%d | %d/%d | %s | %s |\n",
        kRows[r].symbol, kRows[r].label, t.detected, t.n, t.isolated, t.n,
        fmt("%.3f", t.td_mean()).c_str(), fmt("%.3f", t.e_mean()).c_str(), u.detected, u.n,
        u.isolated, u.n, fmt("%.3f", u.td_mean()).c_str(), fmt("%.3f", u.e_mean()).c_str());
    add(line);
  }

  add("\n### Double faults: IMUs 1 and 2 get the same fault at the same instant\n\n"
      "healthy in charge: at the end of the flight the output comes from IMU 3 alone and IMU 3 was "
      "never "
      "declared faulty. t_both: fault time until both faulty IMUs are isolated (mean).\n\n"
      "| sensor | fault | triplex-ukf healthy in charge | triplex-ukf t_both | triplex-ukf e_max "
      "max | triplex healthy in charge | triplex wrong isolations |\n"
      "| --- | --- | --- | --- | --- | --- | --- |\n");
  int dbl_ok = 0, dbl_n = 0, dbl_hw_ok = 0;
  for (std::size_t r = 0; r < kRows.size(); ++r) {
    int ok_u = 0, ok_t = 0, wrong_t = 0, n_iso = 0;
    double tsum = 0.0, emax = 0.0;
    for (const auto& rr : dbl[r]) {
      const auto& u = rr.mode[2];
      const auto& t = rr.mode[1];
      const bool okU = u.final_source == 3 && !u.wrong;
      ok_u += okU;
      ok_t += t.final_source == 3 && !t.wrong;
      wrong_t += t.wrong;
      if (u.t_isolated >= 0.0) tsum += u.t_isolated, ++n_iso;
      emax = std::max(emax, u.e_max);
    }
    dbl_ok += ok_u;
    dbl_hw_ok += ok_t;
    dbl_n += static_cast<int>(dbl[r].size());
    std::snprintf(line, sizeof line, "| %s | %s | %d/%zu | %s | %s | %d/%zu | %d |\n",
                  kRows[r].symbol, kRows[r].label, ok_u, dbl[r].size(),
                  fmt("%.3f", n_iso ? tsum / n_iso : NAN).c_str(), fmt("%.3f", emax).c_str(), ok_t,
                  dbl[r].size(), wrong_t);
    add(line);
  }
  std::snprintf(line, sizeof line,
                "\nDouble faults left on the healthy IMU: triplex-ukf **%d of %d**, plain triplex "
                "%d of %d.\n\n",
                dbl_ok, dbl_n, dbl_hw_ok, dbl_n);
  add(line);

  add("### Fault-free flights\n\n"
      "false alarms: flights with any IMU declared faulty or any automaton Undecidable. alerts: "
      "Normal → Alert "
      "transitions (no output change beyond the Alert policy). Error: angle of the voted attitude "
      "to truth after 2 s. The aggressive and hover flights place each unit at its own point of "
      "the airframe (lever arm, within ±0.12 m per axis of the centre of mass); the paper "
      "flights keep them at the centre.\n\n"
      "| profile | flights | mode | false alarms | alerts | RMS error [rad] | max error [rad] |\n| "
      "--- | --- | --- | --- | --- | --- | --- |\n");
  int total_fa = 0;
  for (int p = 0; p < 3; ++p) {
    const int nflights = std::max(clean, p == 0 ? n_ref : 0);
    for (int m = 0; m < kModes; ++m) {
      int fa = 0, alerts = 0;
      double sq = 0.0, mx = 0.0;
      std::int64_t cnt = 0;
      for (int k = 0; k < nflights; ++k) {
        const auto& r = clean_res[static_cast<std::size_t>(k)][static_cast<std::size_t>(p)]
                            .mode[static_cast<std::size_t>(m)];
        fa += r.wrong || r.undecidable || r.early || r.no_output;
        alerts += r.alerts;
        sq += r.err_sq;
        cnt += r.err_n;
        mx = std::max(mx, r.err_max);
      }
      total_fa += fa;
      std::snprintf(line, sizeof line, "| %s | %d | %s | %d | %d | %.4f | %.4f |\n",
                    sim::to_string(profiles[p]), nflights, to_string(bench::kVoteModes[m]), fa,
                    alerts, cnt ? std::sqrt(sq / static_cast<double>(cnt)) : 0.0, mx);
      add(line);
    }
  }
  std::snprintf(line, sizeof line,
                "\nFalse alarms over all fault-free flights and modes: **%d**.\n\n", total_fa);
  add(line);
  add("### Real recordings (tests/data)\n\n"
      "single: the per-IMU checks (exact repeats, link) on the recording; duplex: the recording "
      "against a "
      "second unit made from it by the simulator's sensor-error model (ftimu::sim::RecordedUnit, "
      "seed 7).\n\n"
      "| recording | rows | single: false alarms | duplex: false alarms | duplex: alerts | first "
      "alarm |\n| --- | --- | --- | --- | --- | --- |\n");
  for (const RealResult& r : real) {
    std::snprintf(line, sizeof line, "| %s | %zu | %d | %d | %d | %s |\n", r.name.c_str(), r.rows,
                  r.single_alarms, r.duplex_alarms, r.duplex_alerts,
                  r.first.empty() ? "–" : r.first.c_str());
    add(line);
  }
  std::FILE* f = std::fopen(report.c_str(), "wb");
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", report.c_str());
    return 1;
  }
  std::fwrite(md.data(), 1, md.size(), f);
  std::fclose(f);
  std::fprintf(stderr, "wrote %s (%.0f s)\n", report.c_str(), seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-fdir", kUsage, argc, argv, run);
}
