// Numbers in and out of the CSV logs without printf and strtod (number_text.hpp,
// csv.cpp): the text written is byte for byte printf's, and a field reads as strtod
// read it. Seeded values over the whole double range.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/formats/number_text.hpp"
#include "temp_dir.hpp"

using namespace ftimu;

namespace {

std::string printf_text(const char* format, double v) {
  char buf[400];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Values a log holds and values it never should: every decade from 1e-310 to 1e308,
// both signs, ties at the rounding digit, zero, infinities and NaNs of either sign.
std::vector<double> test_values() {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  std::vector<double> v = {0.0,
                           -0.0,
                           0.5,
                           1.5,
                           2.5,
                           0.125,
                           1e-7,
                           123456789.5,
                           9.9999999995,
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           -std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max()};
  for (int e = -310; e <= 307; ++e)
    for (int k = 0; k < 4; ++k) {
      const double x = mantissa(rng) * std::pow(10.0, e);
      v.push_back(x);
      v.push_back(-x);
    }
  return v;
}

}  // namespace

TEST_CASE("numbers are written as printf wrote them", "[csv][number_text]") {
  for (const double x : test_values()) {
    INFO("value " << printf_text("%.17g", x));
    for (int p : {6, 9}) {
      std::string s;
      io::append_general(s, x, p);
      CHECK(s == printf_text(p == 6 ? "%.6g" : "%.9g", x));
    }
    if (std::isfinite(x)) {
      std::string f0, f6;
      io::append_fixed(f0, x, 0);
      io::append_fixed(f6, x, 6);
      CHECK(f0 == printf_text("%.0f", x));
      CHECK(f6 == printf_text("%.6f", x));
    }
  }
  for (long long n : {0LL, 7LL, -1LL, 2147483647LL, -2147483648LL}) {
    std::string s;
    io::append_integer(s, n);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld", n);
    CHECK(s == buf);
  }
  CHECK(io::format_seconds(1'500'000'000) == "1.500000");
  CHECK(io::format_seconds(-5'000) == "-0.000005");
  CHECK(io::format_seconds(12'345'678'901) == "12.345678901");
  CHECK(io::format_seconds(20'000'000'010) == "20.00000001");
}

TEST_CASE("a field reads as strtod reads it, and what strtod refuses is still refused",
          "[csv][number_text]") {
  test::TempDir dir;
  // The forms from_chars does not take go through strtod: '+', a tab, hexadecimal,
  // overflow to infinity, underflow to a denormal.
  const std::string path = dir.write("forms.csv",
                                     "a,b,c,d,e,f,g\n"
                                     "+1.5,\t2,0x1p3,1e400,1e-320, 7 ,-nan\n"
                                     "3,4,5,6,7,8,9,extra,1.5x,\n");
  io::CsvReader csv(path);
  std::vector<double> f;
  REQUIRE(csv.next(f));
  REQUIRE(f.size() == 7);
  CHECK(f[0] == 1.5);
  CHECK(f[1] == 2.0);
  CHECK(f[2] == 8.0);
  CHECK(std::isinf(f[3]));
  CHECK(f[4] == std::strtod("1e-320", nullptr));
  CHECK(f[5] == 7.0);
  CHECK(std::isnan(f[6]));
  REQUIRE(csv.next(f));
  REQUIRE(f.size() == 10);
  CHECK(f[6] == 9.0);
  CHECK(std::isnan(f[7]));  // later columns: a number where they hold one, else nan
  CHECK(std::isnan(f[8]));
  CHECK(std::isnan(f[9]));
  CHECK_FALSE(csv.next(f));

  for (const char* bad : {"1.5x", "abc", "", "1 2", "0x"}) {
    const std::string p = dir.write("bad.csv", std::string("a,b\n1,") + bad + "\n");
    io::CsvReader r(p);
    std::vector<double> g;
    INFO("field '" << bad << "'");
    CHECK_THROWS_WITH(r.next(g), Catch::Contains("bad.csv:2: column 'b': not a number: '" +
                                                 std::string(bad) + "'"));
  }
}
