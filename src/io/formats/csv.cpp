#include "ftimu/io/formats/csv.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "ftimu/io/common/tmp_cleanup.hpp"
#include "ftimu/io/formats/number_text.hpp"
#include "ftimu/io/formats/output_target.hpp"

namespace ftimu::io {
namespace {

std::string locate(const std::string& file, std::size_t line, const std::string& message) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + message : file + ": " + message;
}

// Field `k` of a line: from `start` to the next comma (or the end), spaces and a
// carriage return trimmed at the end, spaces at the front. Returns where the next field
// starts (npos after the last).
std::size_t next_field(std::string_view s, std::size_t start, std::string_view& field) {
  const std::size_t comma = s.find(',', start);
  field = s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
  while (!field.empty() && (field.back() == ' ' || field.back() == '\r')) field.remove_suffix(1);
  while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
  return comma == std::string_view::npos ? std::string_view::npos : comma + 1;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::string_view field;
  for (std::size_t start = 0; start != std::string_view::npos;) {
    start = next_field(s, start, field);
    out.emplace_back(field);
  }
  return out;
}

// The whole field as a number, as strtod reads it: std::from_chars (no allocation, no
// locale) for the plain decimal forms every log holds; strtod for what from_chars does
// not take (a leading '+' or tab, hexadecimal), so both accept the same text and give
// the same double (each rounds correctly).
bool parse_number(std::string_view field, double& v) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto r = std::from_chars(field.data(), end, v);
  if (r.ec == std::errc() && r.ptr == end) return true;
  const std::string text(field);
  char* stop = nullptr;
  v = std::strtod(text.c_str(), &stop);
  return stop != text.c_str() && *stop == '\0';
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

InputError::InputError(std::string file, std::size_t line, const std::string& message)
    : std::runtime_error(locate(file, line, message)), file_(std::move(file)), line_(line) {}

CsvReader::CsvReader(const std::string& path) : path_(path) {
  gz_ = gzopen(path.c_str(), "rb");
  if (gz_ == nullptr)
    throw InputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  // A constructor that throws runs no destructor: close the file here, or every
  // rejected file leaks its descriptor and zlib's buffers (found by fuzz_csv).
  try {
    std::string first;
    if (!read_line(first)) fail("empty file: no header row");
    header_ = split(first);
  } catch (...) {
    gzclose(static_cast<gzFile>(gz_));
    gz_ = nullptr;
    throw;
  }
}

CsvReader::~CsvReader() {
  if (gz_ != nullptr) gzclose(static_cast<gzFile>(gz_));
}

void CsvReader::fail(const std::string& message) const {
  throw InputError(path_, line_, message);
}

bool CsvReader::read_line(std::string& out) {
  out.clear();
  auto* gz = static_cast<gzFile>(gz_);
  char chunk[4096];
  while (true) {
    if (gzgets(gz, chunk, sizeof chunk) == nullptr) {
      int err = 0;
      const char* msg = gzerror(gz, &err);
      if (err != Z_OK && err != Z_STREAM_END) fail(std::string("read error: ") + msg);
      if (out.empty()) return false;
      ++line_;
      return true;  // last line without a newline
    }
    out += chunk;
    if (!out.empty() && out.back() == '\n') {
      out.pop_back();
      if (!out.empty() && out.back() == '\r') out.pop_back();
      ++line_;
      return true;
    }
  }
}

std::size_t CsvReader::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw InputError(path_, 1, "header has no column '" + name + "'");
}

void CsvReader::require_prefix(const std::vector<std::string>& names) {
  std::string expected;
  for (const auto& n : names) expected += (expected.empty() ? "" : ",") + n;
  bool ok = header_.size() >= names.size();
  for (std::size_t i = 0; ok && i < names.size(); ++i) ok = header_[i] == names[i];
  if (!ok) throw InputError(path_, 1, "bad header: expected it to begin '" + expected + "'");
  required_ = names.size();
}

bool CsvReader::next(std::vector<double>& fields) {
  const std::size_t required = required_ > 0 ? required_ : header_.size();
  while (read_line(buffer_)) {
    const std::size_t first = buffer_.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    // Named for what it is: split into fields, it read as "truncated line: 1 fields".
    if (buffer_[first] == '#')
      fail("a comment line: CSV logs (docs/CONVENTIONS.md) have a header row and data rows only");
    const std::size_t count =
        static_cast<std::size_t>(std::count(buffer_.begin(), buffer_.end(), ',')) + 1;
    if (count < required)
      fail("truncated line: " + std::to_string(count) + " fields, at least " +
           std::to_string(required) + " needed");
    // Later columns are the file's own business (named or not, any text or none):
    // a number where they hold one, else nan, and never an error.
    fields.assign(std::max(count, header_.size()), std::nan(""));
    std::string_view field;
    std::size_t start = 0;
    for (std::size_t i = 0; i < count; ++i) {
      start = next_field(buffer_, start, field);
      double v = 0.0;
      if (!parse_number(field, v)) {
        if (i < required)
          fail("column '" + header_[i] + "': not a number: '" + std::string(field) + "'");
        continue;
      }
      fields[i] = v;
    }
    return true;
  }
  return false;
}

ImuLogReader::ImuLogReader(const std::string& path, RepeatedTime repeated)
    : csv_(path), repeated_(repeated) {
  csv_.require_prefix({"t", "ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"});
}

// A non-finite magnetometer value is allowed only as "no sample": nan in all three.
void ImuLogReader::check_no_mag_sample(const Vec3& m) const {
  static const char* const kMag[] = {"mx", "my", "mz"};
  const char* finite = nullptr;
  for (int i = 0; i < 3; ++i) {
    if (std::isinf(m[i]))
      csv_.fail(std::string("column '") + kMag[i] +
                "' is infinite: a magnetometer value is a finite number, or nan in mx, my and "
                "mz for no sample");
    if (std::isfinite(m[i]) && finite == nullptr) finite = kMag[i];
  }
  if (finite == nullptr) return;
  for (int i = 0; i < 3; ++i)
    if (std::isnan(m[i]))
      csv_.fail(std::string("column '") + kMag[i] + "' is nan but '" + finite +
                "' is not: no magnetometer sample is nan in mx, my and mz");
}

bool ImuLogReader::next(ImuSample& sample, double& t_seconds) {
  static const char* const kNames[] = {"t", "ax", "ay", "az", "gx", "gy", "gz"};
  for (;;) {
    if (!csv_.next(row_)) return false;
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(row_[i]))
        csv_.fail(std::string("column '") + kNames[i] + "' is not finite");
    if (repeated_ != RepeatedTime::kDrop || !last_t_ || row_[0] != *last_t_) break;
    ++dropped_repeats_;
  }
  const double t = row_[0];
  if (last_t_ && t <= *last_t_)
    csv_.fail("time does not increase: t=" + std::to_string(t) +
              " after t=" + std::to_string(*last_t_));
  last_t_ = t;
  t_seconds = t;
  sample.t_ns = seconds_to_ns(t);
  sample.accel = Vec3(row_[1], row_[2], row_[3]);
  sample.gyro = Vec3(row_[4], row_[5], row_[6]);
  const Vec3 m(row_[7], row_[8], row_[9]);
  sample.mag_valid = m.allFinite();
  if (!sample.mag_valid) check_no_mag_sample(m);
  sample.mag = sample.mag_valid ? m : Vec3::Zero();
  return true;
}

std::vector<ImuSample> read_imu_log(const std::string& path, std::vector<double>* t_seconds) {
  ImuLogReader reader(path);
  std::vector<ImuSample> out;
  ImuSample s;
  double t = 0.0;
  while (reader.next(s, t)) {
    out.push_back(s);
    if (t_seconds) t_seconds->push_back(t);
  }
  return out;
}

double median_sample_period(const std::string& path, int rows) {
  ImuLogReader reader(path);
  std::vector<double> steps;
  ImuSample s;
  double t = 0.0, last = 0.0;
  for (int k = 0; k < rows && reader.next(s, t); ++k) {
    if (k > 0) steps.push_back(t - last);
    last = t;
  }
  if (steps.empty()) return 0.0;
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

std::vector<AttitudeRow> read_attitude_log(const std::string& path,
                                           std::vector<std::string>* extra_names) {
  CsvReader csv(path);
  csv.require_prefix({"t", "qw", "qx", "qy", "qz"});
  if (extra_names) extra_names->assign(csv.header().begin() + 5, csv.header().end());
  std::vector<AttitudeRow> rows;
  std::vector<double> f;
  while (csv.next(f)) {
    AttitudeRow r;
    r.t = f[0];
    if (!std::isfinite(r.t)) csv.fail("column 't' is not finite");
    r.q = Quat(f[1], f[2], f[3], f[4]);
    if (r.q.coeffs().allFinite()) {
      const double n = r.q.norm();
      if (std::abs(n - 1.0) > 1e-3)
        csv.fail("quaternion is not unit (norm " + std::to_string(n) + ")");
      r.q.normalize();
    }
    r.extra.assign(f.begin() + 5, f.begin() + static_cast<long>(csv.header().size()));
    rows.push_back(std::move(r));
  }
  return rows;
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : path_(path), gzip_(ends_with(path, ".gz")) {
  const OutputTarget target = resolve_output(path);
  // The temporary file next to the file it replaces: rename() works within one file system.
  if (target.replace) {
    tmp_path_ = target.path + ".tmp." + std::to_string(::getpid());
    cleanup_slot_ = tmp_cleanup::add(tmp_path_);  // before it exists: no window to leak it
  }
  target_path_ = target.path;
  // In place, appending: a FIFO or a terminal does not care, and `--out /dev/stdout
  // >> log` must not truncate what the log already holds.
  const std::string& open_path = target.replace ? tmp_path_ : target_path_;
  if (gzip_)
    gz_ = gzopen(open_path.c_str(), target.replace ? "wb6" : "ab6");
  else
    file_ = std::fopen(open_path.c_str(), target.replace ? "wb" : "ab");
  if (gz_ == nullptr && file_ == nullptr) {
    const int error = errno;
    tmp_cleanup::remove(cleanup_slot_);  // no destructor runs after a throwing constructor
    throw InputError(path, 0, std::string("cannot write: ") + std::strerror(error));
  }
  std::string h;
  for (const auto& name : header) h += (h.empty() ? "" : ",") + name;
  if (!header.empty()) line(h);  // no header: JSON Lines and other plain text
}

CsvWriter::~CsvWriter() {
  if (committed_) return;
  if (gz_ != nullptr) gzclose(static_cast<gzFile>(gz_));
  if (file_ != nullptr) std::fclose(file_);
  // Written in place (a FIFO, a terminal): what was written has been read already.
  if (!tmp_path_.empty()) std::remove(tmp_path_.c_str());
  tmp_cleanup::remove(cleanup_slot_);
}

void CsvWriter::write(const char* data, std::size_t size) {
  bool ok;
  if (gzip_) {
    ok = gzwrite(static_cast<gzFile>(gz_), data, static_cast<unsigned>(size)) ==
         static_cast<int>(size);
  } else {
    ok = std::fwrite(data, 1, size, file_) == size;
  }
  if (!ok) throw InputError(path_, 0, std::string("write failed: ") + std::strerror(errno));
}

void CsvWriter::line(const std::string& text) {
  write(text.data(), text.size());
  write("\n", 1);
}

void CsvWriter::row(const double* values, std::size_t count, int precision) {
  scratch_.clear();
  for (std::size_t i = 0; i < count; ++i) {
    if (i) scratch_ += ',';
    if (std::isnan(values[i])) {
      scratch_ += "nan";
    } else {
      append_general(scratch_, values[i], precision);
    }
  }
  scratch_ += '\n';
  write(scratch_.data(), scratch_.size());
}

void CsvWriter::commit() {
  if (committed_) return;
  committed_ = true;  // whatever fails below, the destructor has nothing left to close
  // The first call that fails and its errno: "disk full?" hid an EISDIR or an EACCES.
  const char* failed = nullptr;
  int error = 0;
  auto check = [&](bool ok, const char* call) {
    if (!ok && failed == nullptr) failed = call, error = errno;
  };
  if (gzip_) {
    check(gzclose(static_cast<gzFile>(gz_)) == Z_OK, "close");
    gz_ = nullptr;
  } else {
    check(std::fflush(file_) == 0, "flush");
    // A FIFO or a terminal has nothing to make durable (and fsync says EINVAL).
    if (!tmp_path_.empty()) check(::fsync(fileno(file_)) == 0, "fsync");
    check(std::fclose(file_) == 0, "close");
    file_ = nullptr;
  }
  if (failed == nullptr && !tmp_path_.empty())
    check(std::rename(tmp_path_.c_str(), target_path_.c_str()) == 0, "rename");
  tmp_cleanup::remove(cleanup_slot_);  // renamed, or removed just below
  if (failed != nullptr) {
    if (!tmp_path_.empty()) std::remove(tmp_path_.c_str());
    throw InputError(
        path_, 0, std::string("cannot finish writing (") + failed + "): " + std::strerror(error));
  }
}

std::string format_seconds(std::int64_t t_ns) {
  const std::uint64_t mag = t_ns < 0 ? 0 - static_cast<std::uint64_t>(t_ns)  // INT64_MIN too
                                     : static_cast<std::uint64_t>(t_ns);
  // "%s%llu.%09llu", then up to three trailing zeros off (the microseconds stay).
  std::string out = t_ns < 0 ? "-" : "";
  append_integer(out, static_cast<long long>(mag / 1000000000u));
  char frac[9];
  std::uint64_t f = mag % 1000000000u;
  for (int k = 8; k >= 0; --k, f /= 10) frac[k] = static_cast<char>('0' + f % 10);
  int len = 9;
  for (int k = 0; k < 3 && frac[len - 1] == '0'; ++k) --len;
  out += '.';
  out.append(frac, static_cast<std::size_t>(len));
  return out;
}

ImuLogWriter::ImuLogWriter(const std::string& path)
    : csv_(path, {"t", "ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"}) {}

void ImuLogWriter::write(const ImuSample& s) {
  const double nan = std::nan("");
  const double v[10] = {ns_to_seconds(s.t_ns),
                        s.accel.x(),
                        s.accel.y(),
                        s.accel.z(),
                        s.gyro.x(),
                        s.gyro.y(),
                        s.gyro.z(),
                        s.mag_valid ? s.mag.x() : nan,
                        s.mag_valid ? s.mag.y() : nan,
                        s.mag_valid ? s.mag.z() : nan};
  // t keeps microseconds exactly; the rest 9 significant digits.
  std::string text;
  append_fixed(text, v[0], 6);
  for (int i = 1; i < 10; ++i) {
    if (std::isnan(v[i])) {
      text += ",nan";
    } else {
      text += ',';
      append_general(text, v[i], 9);
    }
  }
  csv_.line(text);
}

}  // namespace ftimu::io
