// What ftimu-sim, ftimu-sub and ftimu-eval tell their user on stderr: the files
// written, the address listened on, a warning when the datagrams stop, the folder
// that is missing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <regex>
#include <string>
#include <thread>

#include "ftimu/client.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

using ftimu::test::slurp;
using ftimu::test::TempDir;
using namespace std::chrono_literals;

namespace {

std::size_t lines_of(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("ftimu-sim names the files it wrote, their rows and the flight in one line",
          "[sim_tool]") {
  TempDir dir, logs;
  const std::string out = dir.file("flight");
  const int status = ftimu::test::wait_exit(ftimu::test::spawn(
      ftimu::test::tool_path("ftimu-sim"),
      {"--profile", "hover", "--imus", "2", "--rate", "100", "--duration", "2", "--seed", "3",
       "--fault", "imu=2,sensor=gyro,axis=x,type=bias,t=1,value=0.1", "--out", out},
      logs.file("stdout")));
  REQUIRE(status == 0);
  CHECK(slurp(logs.file("stdout")).empty());
  const std::size_t imu1 = lines_of(slurp(out + "/imu1.csv")) - 1;  // header
  const std::size_t imu2 = lines_of(slurp(out + "/imu2.csv")) - 1;
  const std::size_t truth = lines_of(slurp(out + "/truth.csv")) - 1;
  CHECK(imu1 >= 200);
  CHECK(slurp(logs.file("stdout.err")) ==
        "ftimu-sim: wrote " + out + "/: imu1.csv (" + std::to_string(imu1) + " rows), imu2.csv (" +
            std::to_string(imu2) + " rows), truth.csv (" + std::to_string(truth) +
            " rows), scenario.yaml; hover profile, 2.000 s at 100 Hz, seed 3, 1 fault\n");
}

TEST_CASE("ftimu-eval without its recordings names the folder it looked for, prints no table",
          "[eval_tool]") {
  TempDir dir, logs;
  const std::string missing = dir.file("no-such-data");
  const int status = ftimu::test::wait_exit(ftimu::test::spawn(
      ftimu::test::tool_path("ftimu-eval"), {"--data", missing}, logs.file("stdout")));
  CHECK(status == 1);
  CHECK(slurp(logs.file("stdout")).empty());
  const std::string err = slurp(logs.file("stdout.err"));
  INFO(err);
  CHECK(err.find("ftimu-eval: --data " + missing + ": no such directory") == 0);
  CHECK(err.find("filesystem error") == std::string::npos);
}

TEST_CASE("ftimu-sub says where it listens and warns once per 2 s of silence", "[sub_tool]") {
  TempDir logs;
  const std::string err = logs.file("stdout.err");
  const pid_t pid = ftimu::test::spawn(
      ftimu::test::tool_path("ftimu-sub"),
      {"--bind", "127.0.0.1", "--port", "0", "--csv", "--duration", "5.5"}, logs.file("stdout"));
  const std::string warning = "ftimu-sub: no datagram for 2 s on UDP 127.0.0.1:";
  auto wait_for = [&](auto&& done, std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (!done(slurp(err)) && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(10ms);
    return slurp(err);
  };
  const std::regex listening(
      "^ftimu-sub: listening for ftimud datagrams on UDP 127\\.0\\.0\\.1:([0-9]+)\n");
  std::smatch m;
  std::string text =
      wait_for([&](const std::string& t) { return std::regex_search(t, listening); }, 3000ms);
  REQUIRE(std::regex_search(text, m, listening));
  const int port = std::stoi(m[1].str());
  const auto listening_seen = std::chrono::steady_clock::now();

  // Nothing sent: one warning, about 2 s after the start, naming the port.
  text = wait_for([&](const std::string& t) { return occurrences(t, warning) > 0; }, 4000ms);
  REQUIRE(occurrences(text, warning) == 1);
  CHECK(std::chrono::steady_clock::now() - listening_seen >= 1800ms);
  CHECK_THAT(text, Catch::Contains(warning + std::to_string(port) + ": is ftimud running"));

  // A datagram ends the silence; the next one is warned about again, once.
  boost::asio::io_context io;
  boost::asio::ip::udp::socket sender(
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::udp::v4(), 0));
  ftimu::Datagram d;
  d.sequence = 1;
  d.publish_time_ns = 1'000'000;
  d.sample_time_ns = 999'000;
  d.status = ftimu::Datagram::SystemStatus::ok;
  d.source = ftimu::Datagram::Source::blend;
  d.imu_count = 2;
  d.q = {1.0, 0.0, 0.0, 0.0};
  std::array<std::uint8_t, ftimu::Datagram::kSize> bytes{};
  ftimu::encode(d, bytes);
  sender.send_to(boost::asio::buffer(bytes),
                 boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                                                static_cast<std::uint16_t>(port)));
  CHECK(ftimu::test::wait_exit(pid) == 0);
  text = slurp(err);
  CHECK(occurrences(text, warning) == 2);
  CHECK(lines_of(text) == 3);                        // listening, two warnings
  CHECK(lines_of(slurp(logs.file("stdout"))) == 2);  // the CSV header and the datagram
}
