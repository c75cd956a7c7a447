#include "ftimu/io/replay/evaluation.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/io/formats/csv.hpp"

namespace ftimu::io {
namespace fs = std::filesystem;

std::string default_data_dir() {
  if (const char* env = std::getenv("FTIMU_DATA_DIR"); env && *env) return env;
#ifdef FTIMU_SOURCE_DIR
  return (fs::path(FTIMU_SOURCE_DIR) / "tests" / "data").lexically_normal().string();
#else
  return "tests/data";
#endif
}

namespace {

std::vector<Quat> run_filter(const std::vector<ImuSample>& samples, const FilterConfig& config,
                             std::vector<AttitudeEstimate>* trace = nullptr) {
  AttitudeFilter filter(config);
  std::vector<Quat> out;
  out.reserve(samples.size());
  for (const ImuSample& s : samples) {
    const AttitudeEstimate& e = filter.step(s);
    out.push_back(e.initialized ? e.q : Quat(NAN, NAN, NAN, NAN));
    if (trace) trace->push_back(e);
  }
  return out;
}

}  // namespace

std::vector<std::string> broad_trials(const std::string& broad_dir) {
  std::error_code ec;
  if (!fs::is_directory(broad_dir, ec))
    throw std::runtime_error(broad_dir +
                             ": no such directory (the BROAD trials, one folder each holding "
                             "imu1.csv.gz and reference.csv.gz: tests/data/README.md)");
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(broad_dir))
    if (entry.is_directory() && fs::exists(entry.path() / "imu1.csv.gz"))
      out.push_back(entry.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TrialResult evaluate_broad_trial(const std::string& dir, const FilterConfig& config,
                                 std::vector<AttitudeEstimate>* trace) {
  TrialResult r;
  r.name = fs::path(dir).filename().string();
  std::vector<double> t;
  const std::vector<ImuSample> samples = read_imu_log((fs::path(dir) / "imu1.csv.gz").string(), &t);
  const std::string truth_path = (fs::path(dir) / "truth.csv.gz").string();
  std::vector<std::string> extra;
  const std::vector<AttitudeRow> truth = read_attitude_log(truth_path, &extra);
  const auto moving_col = std::find(extra.begin(), extra.end(), "moving");
  if (moving_col == extra.end()) throw InputError(truth_path, 1, "header has no column 'moving'");
  if (truth.size() != samples.size())
    throw InputError(truth_path, 0, "row count differs from imu1.csv.gz");
  const std::size_t mc = static_cast<std::size_t>(moving_col - extra.begin());
  const std::vector<Quat> est = run_filter(samples, config, trace);
  std::vector<Quat> ref(truth.size());
  std::vector<bool> moving(truth.size()), tracked(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ref[i] = truth[i].q;
    moving[i] = truth[i].extra[mc] > 0.5;
    tracked[i] = true;
  }
  r.error = heading_free_error(est, ref, moving);
  // The whole trial with the same offset, for plots.
  const Quat turn(Eigen::AngleAxisd(r.error.heading_offset_rad, Vec3::UnitZ()));
  r.t = t;
  r.truth = ref;
  r.error_all.resize(est.size());
  for (std::size_t i = 0; i < est.size(); ++i)
    r.error_all[i] = (est[i].coeffs().allFinite() && ref[i].coeffs().allFinite())
                         ? angle_between(turn * est[i], ref[i])
                         : NAN;
  r.duration_s = t.empty() ? 0.0 : t.back() - t.front();
  return r;
}

ReferenceFlightResult evaluate_reference_flight(const std::string& dir, const FilterConfig& config,
                                                double settle_s) {
  std::vector<double> t;
  const std::vector<ImuSample> samples = read_imu_log((fs::path(dir) / "imu1.csv.gz").string(), &t);
  const std::vector<AttitudeRow> ref_rows =
      read_attitude_log((fs::path(dir) / "reference.csv.gz").string());
  const std::vector<Quat> est = run_filter(samples, config);
  // Reference interpolated (slerp) onto the IMU times; no value across a reference gap > 0.1 s.
  std::vector<Quat> ref(samples.size(), Quat(NAN, NAN, NAN, NAN));
  std::vector<bool> use(samples.size(), false);
  std::size_t j = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    while (j + 1 < ref_rows.size() && ref_rows[j + 1].t < t[i]) ++j;
    if (j + 1 >= ref_rows.size() || ref_rows[j].t > t[i]) continue;
    const double span = ref_rows[j + 1].t - ref_rows[j].t;
    if (span <= 0.0 || span > 0.1) continue;
    const double a = (t[i] - ref_rows[j].t) / span;
    ref[i] = ref_rows[j].q.slerp(a, ref_rows[j + 1].q);
    use[i] = t[i] - t.front() >= settle_s;
  }
  ReferenceFlightResult r;
  r.rms = euler_rms(est, ref, use);
  r.rows = r.rms.rows;
  r.duration_s = t.empty() ? 0.0 : t.back() - t.front();
  return r;
}

}  // namespace ftimu::io
