// Output written behind the replay (row_writer.hpp): the file is the one written in
// place, line for line, and a failed write reaches the replay's thread.
#include <catch2/catch.hpp>

#include <string>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/formats/number_text.hpp"
#include "ftimu/io/replay/row_writer.hpp"
#include "temp_dir.hpp"

using ftimu::test::slurp;
using ftimu::test::TempDir;

namespace {

struct Row {
  long long k;
  double x;
};

void format_row(const Row& r, std::string& line) {
  ftimu::io::append_integer(line, r.k);
  line += ',';
  ftimu::io::append_general(line, r.x, 9);
}

}  // namespace

TEST_CASE("row writer: rows written behind make the file written in place, line for line",
          "[row_writer]") {
  TempDir dir;
  constexpr int kRows = 10'000;  // several chunks and a part of one
  {
    ftimu::io::CsvWriter in_place(dir.file("in_place.csv"), {"k", "x"});
    std::string line;
    for (int k = 0; k < kRows; ++k) {
      line.clear();
      format_row({k, k / 7.0}, line);
      in_place.line(line);
    }
    in_place.commit();
  }
  ftimu::io::CsvWriter out(dir.file("behind.csv"), {"k", "x"});
  ftimu::io::BackgroundRowWriter<Row> behind(out, format_row);
  for (int k = 0; k < kRows; ++k) behind.push({k, k / 7.0});
  behind.finish();
  out.commit();
  CHECK(slurp(dir.file("behind.csv")) == slurp(dir.file("in_place.csv")));
}

TEST_CASE("row writer: a write that fails behind the replay is thrown on the replay's thread",
          "[row_writer]") {
  // /dev/full: every write fails with ENOSPC, as on a full disk.
  ftimu::io::CsvWriter out("/dev/full", {});
  ftimu::io::BackgroundRowWriter<Row> behind(out, format_row);
  CHECK_THROWS_WITH(
      [&] {
        for (int k = 0; k < 1'000'000; ++k) behind.push({k, 1.0});
        behind.finish();
      }(),
      Catch::Contains("/dev/full") && Catch::Contains("write failed"));
}
