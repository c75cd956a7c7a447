// Writes the generated seed corpora (fuzz/corpus/NAME/seed-*): valid frames of
// every message kind from our own encoders, alone, back to back and behind
// garbage (the first byte of each input is where the harness cuts it), and the
// default scenario resolved, which spells out every scenario key. Run by
// `tools/fuzz seeds`; the shipped YAML and CSV seeds are copied by the script.
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "ftimu/core/protocol/mavlink.hpp"
#include "ftimu/core/protocol/native_frame.hpp"
#include "ftimu/io/sim/sim_scenario.hpp"

using namespace ftimu;
using Bytes = std::vector<std::uint8_t>;

namespace {

void write(const std::string& dir, const std::string& name, std::uint8_t cut, const Bytes& b) {
  std::ofstream out(dir + "/seed-" + name, std::ios::binary);
  out.put(static_cast<char>(cut));
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

template <typename... M>
Bytes frame(std::uint8_t version, std::uint8_t seq, const M&... m) {
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  const MavlinkHeader h{seq, 1, 1, version};
  const std::size_t n = mavlink_encode(h, m..., buf);
  return Bytes(buf.begin(), buf.begin() + static_cast<long>(n));
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

void mavlink(const std::string& dir) {
  MavHighresImu hi;
  hi.time_usec = 123456789;
  hi.acc = {0.1f, -0.2f, -9.81f};
  hi.gyro = {0.01f, 0.02f, -0.03f};
  hi.mag = {0.2f, 0.01f, 0.4f};
  hi.fields_updated = kHighresAccelBits | kHighresGyroBits | kHighresMagBits;
  hi.id = 1;
  MavScaledImu sc;
  sc.time_boot_ms = 5000;
  sc.acc = {10, -20, -1000};
  sc.gyro = {5, -5, 1};
  sc.mag = {200, 10, 400};
  sc.temperature = 2500;
  MavAttitudeQuaternion aq;
  aq.q = {0.7071f, 0.0f, 0.7071f, 0.0f};
  const MavHeartbeat hb;
  for (std::uint8_t v : {1, 2}) {
    const std::string s = "v" + std::to_string(v) + "-";
    write(dir, s + "highres", 0, frame(v, 0, hi));
    write(dir, s + "scaled", 0, frame(v, 0, MavImuKind::scaled, sc));
    write(dir, s + "scaled2", 0, frame(v, 0, MavImuKind::scaled2, sc));
    write(dir, s + "scaled3", 0, frame(v, 0, MavImuKind::scaled3, sc));
    write(dir, s + "attitude", 0, frame(v, 0, aq));
    write(dir, s + "heartbeat", 0, frame(v, 0, hb));
    // A sequence gap, then a frame cut in two by the chunk boundary.
    write(dir, s + "stream", 128,
          cat({frame(v, 0, hi), frame(v, 1, MavImuKind::scaled, sc), frame(v, 5, hb),
               frame(v, 6, MavImuKind::scaled3, sc)}));
    // Garbage with false STX bytes before a good frame.
    write(dir, s + "resync", 40,
          cat({{0xFD, 0x09, 0x00, 0xFE, 0x20, 0x55, 0xFD}, frame(v, 3, hi)}));
  }
}

void native(const std::string& dir) {
  NativeImuFrame f;
  f.seq = 7;
  f.device_time_us = 1'000'000;
  f.sample.accel = Vec3(0.1, -0.2, -9.81);
  f.sample.gyro = Vec3(0.01, 0.0, -0.02);
  f.sample.mag = Vec3(0.2, 0.0, 0.4);
  f.sample.mag_valid = true;
  auto enc = [](const NativeImuFrame& g) {
    std::array<std::uint8_t, kNativeWireSize> b{};
    native_encode(g, b);
    return Bytes(b.begin(), b.end());
  };
  const Bytes a = enc(f);
  f.seq = 9;  // a gap of one
  f.sample.mag_valid = false;
  const Bytes b = enc(f);
  write(dir, "frame", 0, a);
  write(dir, "two-frames-gap", 128, cat({{0x00, 0x00}, a, b}));
  write(dir, "garbage-then-frame", 60, cat({{0x11, 0x22, 0x33}, a}));
}

void scenario(const std::string& dir) {
  sim::Scenario s;
  s.faults.push_back(sim::parse_fault("imu=1,type=stall,t=20"));
  s.faults.push_back(sim::parse_fault("imu=2,sensor=accel,axis=z,type=spikes,t=5,value=3,rate=2"));
  std::ofstream(dir + "/seed-resolved-default.yaml") << io::sim_scenario_to_yaml(sim::resolve(s));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string corpus = argv[1];
  mavlink(corpus + "/mavlink");
  native(corpus + "/native_frame");
  scenario(corpus + "/scenario");
  return 0;
}
