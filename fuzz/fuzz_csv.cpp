// The CSV readers (IMU log and attitude log of docs/CONVENTIONS.md; zlib reads the
// file, so gzip input is fuzzed too). The readers take a path, so the input goes
// into a memfd opened by its /proc/self/fd name: no file system, no cleanup.
// Bad input must come out as io::InputError naming the file; what the readers
// return must meet the conventions they check.
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/io/formats/csv.hpp"
#include "fuzz_check.hpp"

using namespace ftimu;

namespace {

void read_imu(const std::string& path) {
  try {
    io::ImuLogReader r(path);
    ImuSample s;
    double t = 0.0;
    double last = -INFINITY;
    while (r.next(s, t)) {
      FUZZ_CHECK(std::isfinite(t) && t > last);
      last = t;
      FUZZ_CHECK(s.accel.allFinite() && s.gyro.allFinite());
      FUZZ_CHECK(s.mag_valid ? s.mag.allFinite() : s.mag.isZero());
    }
  } catch (const io::InputError& e) {
    FUZZ_CHECK(e.file() == path);
  }
}

void read_attitude(const std::string& path) {
  try {
    std::vector<std::string> extra;
    for (const io::AttitudeRow& row : io::read_attitude_log(path, &extra)) {
      FUZZ_CHECK(std::isfinite(row.t));
      FUZZ_CHECK(row.extra.size() == extra.size());
      if (row.q.coeffs().allFinite()) FUZZ_CHECK(std::abs(row.q.norm() - 1.0) < 1e-9);
    }
  } catch (const io::InputError& e) {
    FUZZ_CHECK(e.file() == path);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const int fd = memfd_create("fuzz_csv", 0);
  FUZZ_CHECK(fd >= 0);
  FUZZ_CHECK(ftruncate(fd, 0) == 0);
  FUZZ_CHECK(pwrite(fd, data, size, 0) == static_cast<ssize_t>(size));
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  read_imu(path);
  read_attitude(path);
  return 0;
}
