// CSV files of docs/CONVENTIONS.md: IMU logs, truth/reference attitude, replay output.
// Reading accepts plain `.csv` and gzip `.csv.gz` (zlib reads both). Writing a
// regular file goes to a temporary file that is renamed into place by commit(),
// so a failed or interrupted run never leaves a half-written file that looks
// complete; a FIFO or a character device is written in place (output_target.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu::io {

// A bad input file: what() is "FILE:LINE: message" (LINE omitted when 0).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, const std::string& message);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }

 private:
  std::string file_;
  std::size_t line_;
};

// Reads a CSV file line by line and splits it into numeric fields.
class CsvReader {
 public:
  explicit CsvReader(const std::string& path);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  const std::vector<std::string>& header() const { return header_; }
  // Index of a header column, or throws InputError naming the file.
  std::size_t column(const std::string& name) const;
  // Requires the header to begin with exactly these names, and from then on only
  // these columns in each row (docs/CONVENTIONS.md: further columns are allowed and ignored).
  void require_prefix(const std::vector<std::string>& names);
  // Next data row as numbers (`nan` allowed), at least one per header column; false
  // at end of file. Empty lines are skipped. The required columns (all of the
  // header's without require_prefix) must be there and be numbers; later ones are
  // nan where missing or not a number.
  bool next(std::vector<double>& fields);
  std::size_t line() const { return line_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& message) const;

 private:
  bool read_line(std::string& out);
  std::string path_;
  void* gz_ = nullptr;  // gzFile
  std::size_t line_ = 0;
  std::vector<std::string> header_;
  std::size_t required_ = 0;  // 0: every header column
  std::string buffer_;
};

// An IMU log: header `t,ax,ay,az,gx,gy,gz,mx,my,mz[,...]`. Checks what the
// conventions demand: finite t strictly increasing, no NaN accelerometer or gyro.
class ImuLogReader {
 public:
  // What a row whose t equals the previous row's does: an error (the contract), or,
  // for recordings known to carry that device artefact (two Xsens DOT rows stamped
  // alike, ../shared/data/ansfl-mimu), dropped and counted. A t that goes back is an
  // error either way.
  enum class RepeatedTime { kError, kDrop };
  explicit ImuLogReader(const std::string& path, RepeatedTime repeated = RepeatedTime::kError);
  std::size_t dropped_repeats() const { return dropped_repeats_; }
  // Next sample; false at end of file. Throws InputError on a bad row.
  bool next(ImuSample& sample, double& t_seconds);
  const std::string& path() const { return csv_.path(); }

 private:
  void check_no_mag_sample(const Vec3& m) const;
  CsvReader csv_;
  RepeatedTime repeated_;
  std::size_t dropped_repeats_ = 0;
  std::vector<double> row_;
  std::optional<double> last_t_;
};

struct AttitudeRow {
  double t = 0.0;
  Quat q = Quat::Identity();  // body to NED; NaN components where tracking was lost
  std::vector<double> extra;  // the columns after qz, in file order
};

// Truth or reference attitude: header `t,qw,qx,qy,qz[,...]`.
std::vector<AttitudeRow> read_attitude_log(const std::string& path,
                                           std::vector<std::string>* extra_names = nullptr);

// The median time step of an IMU log's first `rows` rows, s (robust to a gap or a
// jittered row); 0 when the log has fewer than two rows. Reads only those rows.
double median_sample_period(const std::string& path, int rows = 257);

// Whole IMU log in memory (for replay and evaluation tools, not for the hot path).
std::vector<ImuSample> read_imu_log(const std::string& path,
                                    std::vector<double>* t_seconds = nullptr);

// Writes CSV atomically: rows go to PATH.tmp.PID, commit() renames onto PATH
// (PATH with its symlinks followed; a FIFO or device is written in place).
// Destroyed without commit(): the temporary file is removed. `.gz` paths are gzipped.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // One row; each value printed with `%.*g` (`nan` for NaN) at the given precision.
  void row(const double* values, std::size_t count, int precision = 9);
  void row(const std::vector<double>& values, int precision = 9) {
    row(values.data(), values.size(), precision);
  }
  // Raw text for one whole line (without the newline).
  void line(const std::string& text);
  void commit();

 private:
  void write(const char* data, std::size_t size);
  std::string path_;         // as the user gave it, for messages
  std::string target_path_;  // with its symlinks followed
  std::string tmp_path_;     // empty: written in place
  int cleanup_slot_ = -1;    // tmp_path_ in tmp_cleanup, removed on SIGTERM/SIGINT
  bool gzip_ = false;
  void* gz_ = nullptr;  // gzFile when gzip_
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  std::string scratch_;
};

// A time in seconds as the replay writes it, in every mode and in --events:
// exactly from the integer nanoseconds (no rounding through a double), with at
// least six decimals, so it reads like the logs' `%.6f` t and a microsecond
// input comes back as it went in, and with the nanoseconds where there are any,
// so no time the pipeline carries is lost. 0 -> "0.000000", 2.005 s ->
// "2.005000", 1 s + 1 ns -> "1.000000001".
std::string format_seconds(std::int64_t t_ns);

// Writes an IMU log in the conventions' format (NaN magnetometer when !mag_valid).
class ImuLogWriter {
 public:
  explicit ImuLogWriter(const std::string& path);
  void write(const ImuSample& sample);
  void commit() { csv_.commit(); }

 private:
  CsvWriter csv_;
};

}  // namespace ftimu::io
