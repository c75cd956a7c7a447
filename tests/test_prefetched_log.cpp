// The IMU log read ahead on its own thread (prefetched_log.hpp): the same rows as the
// reader, in order; a bad row's error where the reader throws it, after the rows
// before it; and a consumer that stops early does not wait for the rest. Run under
// ThreadSanitizer in CI (.ci/run).
#include <catch2/catch.hpp>

#include <string>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/prefetched_log.hpp"
#include "temp_dir.hpp"

using namespace ftimu;

namespace {

// `rows` rows at 200 Hz, each with its own values, and optionally a bad one at `bad`
// (1-based data row: a time that goes back).
std::string imu_log(int rows, int bad = 0) {
  std::string text = "t,ax,ay,az,gx,gy,gz,mx,my,mz\n";
  for (int k = 0; k < rows; ++k) {
    const double t = k == bad - 1 ? 0.0 : 0.005 * k + 1.0;
    text += std::to_string(t) + "," + std::to_string(0.001 * k) + ",0,-9.8," +
            std::to_string(-0.002 * k) + ",0,0," + (k % 2 ? "0.2,0,0.4" : "nan,nan,nan") + "\n";
  }
  return text;
}

}  // namespace

TEST_CASE("prefetched log: the reader's rows in the reader's order", "[replay][prefetch]") {
  test::TempDir dir;
  const std::string path = dir.write("imu.csv", imu_log(5000));  // several chunks
  io::ImuLogReader direct(path);
  io::PrefetchedImuLog ahead(path);
  ImuSample a, b;
  double ta = 0.0, tb = 0.0;
  int rows = 0;
  while (direct.next(a, ta)) {
    REQUIRE(ahead.next(b, tb));
    CHECK(ta == tb);
    CHECK(a.t_ns == b.t_ns);
    CHECK(a.accel == b.accel);
    CHECK(a.gyro == b.gyro);
    CHECK(a.mag_valid == b.mag_valid);
    if (a.mag_valid) CHECK(a.mag == b.mag);
    ++rows;
  }
  CHECK(rows == 5000);
  CHECK_FALSE(ahead.next(b, tb));
  CHECK_FALSE(ahead.next(b, tb));  // and stays at the end
}

TEST_CASE("prefetched log: a bad row throws where the reader throws, after the rows before it",
          "[replay][prefetch]") {
  test::TempDir dir;
  const std::string path = dir.write("imu.csv", imu_log(3000, 2500));
  io::PrefetchedImuLog ahead(path);
  ImuSample s;
  double t = 0.0;
  int rows = 0;
  try {
    while (ahead.next(s, t)) ++rows;
    FAIL("no error");
  } catch (const io::InputError& e) {
    CHECK(rows == 2499);
    CHECK(e.line() == 2501);  // the header is line 1
    CHECK_THAT(e.what(), Catch::Contains("imu.csv:2501:"));
  }
  CHECK_THROWS_AS(io::PrefetchedImuLog(dir.file("missing.csv")), io::InputError);
}

TEST_CASE("prefetched log: a consumer that stops early does not wait for the rest",
          "[replay][prefetch]") {
  test::TempDir dir;
  const std::string path = dir.write("imu.csv", imu_log(50000));
  for (int stop_after : {0, 1, 1500, 9000}) {
    io::PrefetchedImuLog ahead(path);
    ImuSample s;
    double t = 0.0;
    for (int k = 0; k < stop_after; ++k) REQUIRE(ahead.next(s, t));
  }  // destroyed with the reading thread blocked on a full queue, or still reading
  SUCCEED();
}
