// The feeds of one filter (sensor_feed.hpp): another IMU's accelerometer and
// magnetometer turned into this IMU's frame and units, fresh ones only, each field
// sample once.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "ftimu/core/fdir/sensor_feed.hpp"

using namespace ftimu;

namespace {

ImuSample own_sample(std::int64_t t_ns) {
  ImuSample s;
  s.t_ns = t_ns;
  s.accel = Vec3(0.1, 0.2, -9.8);
  s.gyro = Vec3(0.01, 0.02, 0.03);
  s.mag = Vec3(0.2, 0.0, 0.4);
  s.mag_valid = true;
  return s;
}

// IMU 1 (index 1) seen from IMU 0: its body frame turned 90° about z.
FilterFeeds from_imu1(bool accel, bool mag) {
  FilterFeeds f;
  const Quat turn(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
  if (accel) f.accel = {1, turn, 1.0};
  if (mag) f.mag = {1, turn, 2.0};
  return f;
}

std::array<SourceSample, 2> sources(std::int64_t t_ns) {
  std::array<SourceSample, 2> latest{};
  ImuSample other = own_sample(t_ns);
  other.accel = Vec3(1.0, 0.0, -9.7);
  other.mag = Vec3(0.3, 0.0, 0.5);
  note_source(latest[1], other);
  return latest;
}

}  // namespace

TEST_CASE("a filter on its own sensors steps on its own sample", "[sensor_feed]") {
  SensorFeeder feeder;
  FedFrom fed;
  const ImuSample s = own_sample(1'000'000);
  const auto latest = sources(1'000'000);
  const ImuSample out = feeder.feed(s, FilterFeeds{}, latest, 0.05, fed);
  CHECK(out.accel == s.accel);
  CHECK(out.mag == s.mag);
  CHECK(out.mag_valid);
  CHECK(fed.accel == SensorFeed::kOwn);
  CHECK(fed.mag == SensorFeed::kOwn);
}

TEST_CASE("another IMU's accelerometer is turned into this IMU's frame, its gyro kept",
          "[sensor_feed]") {
  SensorFeeder feeder;
  FedFrom fed;
  const ImuSample s = own_sample(1'000'000);
  const ImuSample out = feeder.feed(s, from_imu1(true, false), sources(995'000), 0.05, fed);
  CHECK(out.accel.x() == Approx(0.0).margin(1e-12));
  CHECK(out.accel.y() == Approx(1.0));
  CHECK(out.accel.z() == Approx(-9.7));
  CHECK(out.gyro == s.gyro);
  CHECK(out.mag == s.mag);  // the magnetometer stays its own
  CHECK(fed.accel == 1);
  CHECK(fed.mag == SensorFeed::kOwn);
}

TEST_CASE("a source older than max_source_age is not fed: a gyro-only step", "[sensor_feed]") {
  SensorFeeder feeder;
  FedFrom fed;
  const ImuSample s = own_sample(1'000'000'000);
  const ImuSample out =
      feeder.feed(s, from_imu1(true, true), sources(1'000'000'000 - 60'000'000), 0.05, fed);
  CHECK_FALSE(out.accel.allFinite());  // the filter skips the accelerometer update
  CHECK(fed.accel == SensorFeed::kNone);
  CHECK_FALSE(out.mag_valid);
  CHECK(fed.mag == SensorFeed::kNone);
}

TEST_CASE("another IMU's field sample is fed once, in this IMU's units", "[sensor_feed]") {
  SensorFeeder feeder;
  FedFrom fed;
  auto latest = sources(1'000'000);
  ImuSample out = feeder.feed(own_sample(1'000'000), from_imu1(false, true), latest, 0.05, fed);
  REQUIRE(out.mag_valid);
  CHECK(out.mag.x() == Approx(0.0).margin(1e-12));
  CHECK(out.mag.y() == Approx(0.6));  // gain 2, turned 90° about z
  CHECK(out.mag.z() == Approx(1.0));
  CHECK(fed.mag == 1);
  // The next gyro step of this IMU, no new field sample of the source: none is fused,
  // and the filter is still fed from IMU 1.
  out = feeder.feed(own_sample(6'000'000), from_imu1(false, true), latest, 0.05, fed);
  CHECK_FALSE(out.mag_valid);
  CHECK(fed.mag == 1);
  // A new accelerometer-only row of the source keeps its last field sample's time.
  ImuSample row = own_sample(7'000'000);
  row.mag_valid = false;
  note_source(latest[1], row);
  out = feeder.feed(own_sample(8'000'000), from_imu1(false, true), latest, 0.05, fed);
  CHECK_FALSE(out.mag_valid);
  row.mag_valid = true;
  note_source(latest[1], row);
  out = feeder.feed(own_sample(9'000'000), from_imu1(false, true), latest, 0.05, fed);
  CHECK(out.mag_valid);
}

TEST_CASE("a magnetometer feed of none leaves the filter without a field sample", "[sensor_feed]") {
  SensorFeeder feeder;
  FedFrom fed;
  FilterFeeds f;
  f.mag.from = SensorFeed::kNone;
  const ImuSample out = feeder.feed(own_sample(1'000'000), f, sources(1'000'000), 0.05, fed);
  CHECK_FALSE(out.mag_valid);
  CHECK(fed.mag == SensorFeed::kNone);
  CHECK(out.accel == own_sample(0).accel);
}
