// The tools' shared command-line glue: option cursor and exit-status policy.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/yaml_config.hpp"

using ftimu::cli::Args;
using ftimu::cli::UsageError;

namespace {

// argv as the tools see it: argv[0] the program name.
struct Argv {
  explicit Argv(std::vector<std::string> a) : s(std::move(a)) {
    s.insert(s.begin(), "ftimu-test");
    for (auto& x : s) p.push_back(x.data());
  }
  int argc() const { return static_cast<int>(p.size()); }
  char** argv() { return p.data(); }
  std::vector<std::string> s;
  std::vector<char*> p;
};

}  // namespace

TEST_CASE("cli: options and their values are read in order", "[cli]") {
  Argv a({"--rate", "200", "--csv", "--name", "imu1"});
  Args args(a.argc(), a.argv());
  REQUIRE(args.next());
  CHECK(args.is("--rate"));
  CHECK(args.number(1.0, 1000.0) == 200.0);
  REQUIRE(args.next());
  CHECK(args.is("--csv"));
  REQUIRE(args.next());
  CHECK(args.value() == "imu1");
  CHECK_FALSE(args.next());
}

TEST_CASE("cli: a missing, malformed or out-of-range value is a usage error naming the option",
          "[cli]") {
  auto error_of = [](std::vector<std::string> v, auto&& read) {
    Argv a(std::move(v));
    Args args(a.argc(), a.argv());
    args.next();
    try {
      read(args);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of({"--rate"}, [](Args& x) { x.value(); }) == "--rate needs a value");
  CHECK(error_of({"--rate", "2OO"}, [](Args& x) { x.number(1, 1000); }) ==
        "--rate: '2OO' is not a number");
  CHECK(error_of({"--rate", "nan"}, [](Args& x) { x.number(1, 1000); }) ==
        "--rate: 'nan' is not a number");
  CHECK(error_of({"--rate", "0"}, [](Args& x) { x.number(1, 1000); }).find("outside") !=
        std::string::npos);
  CHECK(error_of({"--imus", "2.5"}, [](Args& x) { x.integer(1, 3); }) ==
        "--imus: '2.5' is not an integer");
  CHECK(error_of({"--imus", "4"}, [](Args& x) { x.integer(1, 3); }).find("outside [1, 3]") !=
        std::string::npos);
  CHECK(error_of({"--bogus"}, [](Args& x) { x.unknown(); }) == "unknown option '--bogus'");
}

TEST_CASE("cli: run_tool maps what escapes to sysexits-style exit statuses", "[cli]") {
  Argv a({"--x"});
  auto status = [&](auto&& body) {
    return ftimu::cli::run_tool("ftimu-test", "usage\n", a.argc(), a.argv(), body);
  };
  CHECK(status([](Args&) { return 0; }) == 0);
  CHECK(status([](Args&) -> int { throw UsageError("bad"); }) == ftimu::cli::kExitUsage);
  CHECK(status([](Args&) -> int { throw std::invalid_argument("bad value"); }) ==
        ftimu::cli::kExitUsage);
  CHECK(status([](Args&) -> int {
          throw ftimu::io::ConfigError({{"f.yaml", 3, 7, "filter.x", "out of range"}});
        }) == ftimu::io::ConfigError::exit_code);
  CHECK(status([](Args&) -> int { throw std::runtime_error("disk full"); }) ==
        ftimu::cli::kExitFailure);
  Argv h({"--rate", "1", "--help"});
  CHECK(ftimu::cli::run_tool("ftimu-test", "usage\n", h.argc(), h.argv(),
                             [](Args&) -> int { throw std::runtime_error("must not run"); }) == 0);
}
