// The fault monitor's output on fixed flights, against a committed record
// (tests/golden/fdir.txt): every transition, and the voted output every second,
// for simulated flights with each class of fault and for real four-IMU flights, in
// duplex, triplex-ukf and hardware triplex, through the same core as ftimu-replay
// (io::run_recorded_set). A change meant to keep behaviour (issue 22's restructuring) must leave it
// as it is; a change meant to alter it shows here what it altered, and is then recorded anew:
//   FTIMU_UPDATE_GOLDEN=1 build/release/ftimu_tests '[golden]'
// Transitions and discrete fields must match exactly; attitude and rates within
// 1e-6 (x86-64 builds agree bit for bit; a target that fuses multiply-adds differs
// in the last bits, not in a decision).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/sim/flight.hpp"

using namespace ftimu;

namespace {

constexpr double kRowPeriod = 1.0;  // s between recorded output rows
constexpr double kTolerance = 1e-6;

template <class... Parts>
std::string join(const Parts&... parts) {
  std::ostringstream s;
  (s << ... << parts);
  return s.str();
}

// A healthy simulated flight of three IMUs (faults are injected by the run, as into a
// real flight's copy).
io::RecordedFlight simulated(std::uint64_t seed) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 3;
  s.duration = 40.0;
  sim::Flight flight(s);
  io::RecordedFlight r;
  r.name = join("sim seed ", seed);
  r.imus.resize(3);
  r.rate_hz = s.rate;
  sim::FlightStep step;
  while (flight.next(step))
    for (int i = 0; i < 3; ++i)
      if (step.imu[static_cast<std::size_t>(i)])
        r.imus[static_cast<std::size_t>(i)].push_back(*step.imu[static_cast<std::size_t>(i)]);
  r.t0 = 0.0;
  r.t1 = s.duration;
  return r;
}

// One run's record: a header, a line per transition ("e") and an output row ("o")
// every kRowPeriod of sample time.
std::string record(const std::string& title, const io::RecordedFlight& flight,
                   const io::SetRun& base) {
  std::ostringstream out;
  out << "# " << title << "\n";
  double next_row = -1e300;
  char buf[256];
  io::SetRun run = base;
  // States are written as their wire codes (docs/PROTOCOL.md), the record's contract
  // whatever the internal state type: a transition's "from" code needs the IMUs its
  // automaton had isolated before it, which its previous transition left.
  std::array<ImuSet, kSensorCount*(kMaxImus + 1)> isolated{};
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& fv) {
    const double t = ns_to_seconds(v.t_ns);
    for (const MonitorEvent& e : fv.events()) {
      ImuSet& before = isolated[static_cast<std::size_t>(e.sensor) * (kMaxImus + 1) + e.unit];
      std::snprintf(buf, sizeof buf, "e %.6f %d %d %d %d %d\n", ns_to_seconds(e.t_ns),
                    static_cast<int>(e.sensor), state_code(e.from, before),
                    state_code(e.to, e.faulty), e.imu, e.unit);
      before = e.faulty;
      out << buf;
    }
    if (t < next_row) return;
    next_row = (next_row < -1e299 ? t : next_row) + kRowPeriod;
    std::snprintf(buf, sizeof buf,
                  "o %.6f %d %d %d %d%d%d%d %u %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t,
                  static_cast<int>(v.status), static_cast<int>(v.source), v.faulty.bits(),
                  state_code(v.automata[0]), state_code(v.automata[1]), state_code(v.automata[2]),
                  state_code(v.automata[3]), v.reset_counter, v.q.w(), v.q.x(), v.q.y(), v.q.z(),
                  v.rate.x(), v.rate.y(), v.rate.z());
    out << buf;
  };
  const io::SetOutcome o = io::run_recorded_set(flight, run, Config{});
  out << "s " << o.samples << " " << o.no_output << " " << o.false_faults << " " << o.undecidable
      << "\n";
  return out.str();
}

std::string members_name(const std::vector<int>& m) {
  std::ostringstream s;
  s << "IMUs";
  for (int i : m) s << ' ' << i + 1;
  return s.str();
}

// Everything recorded, in a fixed order.
std::string record_all() {
  std::string all;
  const std::vector<int> duplex = {0, 1}, triplex = {0, 1, 2};
  struct SimCase {
    std::uint64_t seed;
    std::vector<std::string> faults;
  };
  const std::vector<SimCase> sims = {
      {11, {}},
      {12, {"imu=2,sensor=accel,axis=y,type=bias,t=15,value=0.2"}},
      {13, {"imu=1,sensor=gyro,axis=x,type=drift,t=12,value=0.05"}},
      {14, {"imu=2,sensor=mag,axis=z,type=bias,t=10,value=0.3"}},
      {15, {"imu=2,sensor=gyro,axis=z,type=frozen,t=20"}},
      {16, {"imu=1,sensor=accel,axis=x,type=zero,t=18"}},
      {17, {"imu=2,sensor=gyro,axis=all,type=noise,t=14,value=20"}},
      {18, {"imu=2,sensor=link,type=dropout,t=20,t_end=24,probability=0.3"}},
      {19,
       {"imu=2,sensor=gyro,axis=y,type=bias,t=10,value=0.5",
        "imu=3,sensor=accel,axis=x,type=bias,t=20,value=0.3"}},
  };
  for (const SimCase& c : sims) {
    const io::RecordedFlight f = simulated(c.seed);
    std::string what = f.name;
    for (const std::string& x : c.faults) what = join(what, " [", x, "]");
    for (const auto& m : {duplex, triplex}) {
      io::SetRun run;
      run.members = m;
      for (const std::string& x : c.faults) {
        const sim::FaultSpec spec = sim::parse_fault(x);
        if (spec.imu > static_cast<int>(m.size())) continue;  // a third IMU's fault, in duplex
        run.faults.push_back(spec);
        run.t_fault = std::min(run.t_fault, run.faults.back().t_start);
      }
      all += record(join(what, ", ", members_name(m)), f, run);
    }
  }
  for (const char* name : {"horizontal/path_1", "straight-1111"}) {
    const io::RecordedFlight f =
        io::load_recorded_flight(io::default_data_dir() + "/ansfl-mimu/" + name, name);
    const double t_fault = 0.5 * (f.t0 + f.t1);
    for (int size : {2, 3}) {
      for (const auto& m : io::imu_sets(static_cast<int>(f.imus.size()), size)) {
        io::SetRun run;
        run.members = m;
        all += record(join(name, ", ", members_name(m), ", healthy"), f, run);
      }
    }
    char fault[160];
    std::snprintf(fault, sizeof fault, "imu=2,sensor=gyro,axis=x,type=bias,t=%.3f,value=0.5",
                  t_fault);
    for (const auto& m : {duplex, triplex}) {
      io::SetRun run;
      run.members = m;
      run.faults = {sim::parse_fault(fault)};
      run.t_fault = t_fault;
      all += record(join(name, ", ", members_name(m), ", ", fault), f, run);
    }
  }
  // Hardware voting (no filter consulted), recorded after the rest so that the record
  // above stays line for line as it was before it was added.
  for (const SimCase& c : sims) {
    const io::RecordedFlight f = simulated(c.seed);
    std::string what = f.name;
    io::SetRun run;
    run.members = triplex;
    run.mode = VoteMode::kTriplex;
    for (const std::string& x : c.faults) {
      what = join(what, " [", x, "]");
      run.faults.push_back(sim::parse_fault(x));
      run.t_fault = std::min(run.t_fault, run.faults.back().t_start);
    }
    all += record(join(what, ", ", members_name(triplex), ", triplex"), f, run);
  }
  for (const char* name : {"horizontal/path_1", "straight-1111"}) {
    const io::RecordedFlight f =
        io::load_recorded_flight(io::default_data_dir() + "/ansfl-mimu/" + name, name);
    const double t_fault = 0.5 * (f.t0 + f.t1);
    for (const auto& m : io::imu_sets(static_cast<int>(f.imus.size()), 3)) {
      io::SetRun run;
      run.members = m;
      run.mode = VoteMode::kTriplex;
      all += record(join(name, ", ", members_name(m), ", triplex, healthy"), f, run);
    }
    char fault[160];
    std::snprintf(fault, sizeof fault, "imu=2,sensor=accel,axis=y,type=bias,t=%.3f,value=3",
                  t_fault);
    io::SetRun run;
    run.members = triplex;
    run.mode = VoteMode::kTriplex;
    run.faults = {sim::parse_fault(fault)};
    run.t_fault = t_fault;
    all += record(join(name, ", ", members_name(triplex), ", triplex, ", fault), f, run);
  }
  return all;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// Empty when the two lines agree: tokens equal, or numbers with a '.' in the
// continuous fields of an output row within kTolerance.
std::string mismatch(const std::string& want, const std::string& got) {
  if (want == got) return {};
  std::istringstream a(want), b(got);
  std::vector<std::string> ta, tb;
  for (std::string t; a >> t;) ta.push_back(t);
  for (std::string t; b >> t;) tb.push_back(t);
  if (ta.size() != tb.size() || ta.empty() || ta[0] != tb[0] || ta[0] != "o") return "differs";
  for (std::size_t k = 0; k < ta.size(); ++k) {
    if (ta[k] == tb[k]) continue;
    if (k < 7) return "field " + std::to_string(k) + " differs";  // time and discrete fields
    if (std::abs(std::strtod(ta[k].c_str(), nullptr) - std::strtod(tb[k].c_str(), nullptr)) >
        kTolerance)
      return join("field ", k, " beyond 1e-6");
  }
  return {};
}

}  // namespace

TEST_CASE("golden: the fault monitor's transitions and output on fixed flights are as recorded",
          "[golden][fdir][data]") {
  const std::string path = std::string(FTIMU_SOURCE_DIR) + "/tests/golden/fdir.txt";
  const std::string got = record_all();
  if (std::getenv("FTIMU_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(path, std::ios::binary) << got;
    WARN("recorded anew: " << path);
    return;
  }
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  std::stringstream want;
  want << in.rdbuf();
  const std::vector<std::string> w = lines(want.str()), g = lines(got);
  std::string title;
  std::size_t k = 0;
  for (; k < w.size() && k < g.size(); ++k) {
    if (w[k].rfind("# ", 0) == 0) title = w[k];
    const std::string why = mismatch(w[k], g[k]);
    if (!why.empty()) {
      INFO(path << ":" << k + 1 << " (" << title << "): " << why << "\n  recorded: " << w[k]
                << "\n  now:      " << g[k]);
      FAIL("the fault monitor's output changed (FTIMU_UPDATE_GOLDEN=1 records it anew)");
    }
  }
  INFO(path << ": " << w.size() << " lines recorded, " << g.size() << " now");
  CHECK(w.size() == g.size());
}
