// The generic strict binder: each class of error with its line:col and key path,
// all errors at once, defaults kept, every field type. Uses its own small structs so
// that it does not depend on the shape of FilterConfig.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "ftimu/io/formats/yaml_config.hpp"

using namespace ftimu::io;

namespace {

enum class Mode { ukf, ekf };

struct Port {
  std::string path = "/dev/null";
  int baud = 115200;
};

struct Sample {
  double rate = 100.0;
  int count = 3;
  std::int64_t big = 1;
  bool enabled = false;
  std::string name = "imu";
  Mode mode = Mode::ukf;
  std::vector<double> weights = {1.0};
  std::vector<int> ids;
  std::vector<std::string> tags;
  std::array<double, 3> lever = {0, 0, 0};
  std::vector<Port> ports;
  struct {
    double a = 1.0;
    double b = 2.0;
  } inner;
  std::string id;  // required
};

void bind_sample(MapBinder& m, Sample& s) {
  m.field("rate", s.rate);
  m.field("count", s.count);
  m.field("big", s.big);
  m.field("enabled", s.enabled);
  m.field("name", s.name);
  m.field("mode", s.mode, {{"ukf", Mode::ukf}, {"ekf", Mode::ekf}});
  m.field("weights", s.weights);
  m.field("ids", s.ids);
  m.field("tags", s.tags);
  m.field("lever", s.lever);
  m.sequence("ports", s.ports, [](MapBinder& p, Port& port) {
    p.field("path", port.path, MapBinder::required);
    p.field("baud", port.baud);
  });
  m.section("inner", [&](MapBinder& i) {
    i.field("a", s.inner.a);
    i.field("b", s.inner.b);
  });
  m.field("id", s.id, MapBinder::required);
}

std::vector<ftimu::ConfigIssue> no_issues(const Sample&) {
  return {};
}

Sample load(const std::string& text,
            std::vector<ftimu::ConfigIssue> (*validate)(const Sample&) = no_issues) {
  return bind_document<Sample>(YamlDocument::from_string(text, "t.yaml"), bind_sample, validate);
}

// The diagnostics that loading `text` throws; fails the test if it does not throw.
std::vector<ConfigDiagnostic> errors_of(
    const std::string& text,
    std::vector<ftimu::ConfigIssue> (*validate)(const Sample&) = no_issues) {
  try {
    load(text, validate);
  } catch (const ConfigError& e) {
    return e.diagnostics();
  }
  FAIL("no ConfigError for:\n" << text);
  return {};
}

std::string only_error(const std::string& text) {
  const auto errors = errors_of(text);
  REQUIRE(errors.size() == 1);
  return errors[0].to_string();
}

}  // namespace

TEST_CASE("yaml config: absent keys keep the struct defaults", "[yaml_config]") {
  const Sample s = load("id: x\nrate: 50\n");
  CHECK(s.rate == 50.0);
  CHECK(s.count == 3);
  CHECK(s.name == "imu");
  CHECK(s.weights == std::vector<double>{1.0});
  CHECK(s.inner.a == 1.0);
  CHECK(s.inner.b == 2.0);
  // An empty section and a section with only comments under it are empty mappings.
  CHECK(load("id: x\ninner:\n  # b: 3\n").inner.b == 2.0);
}

TEST_CASE("yaml config: every field type binds", "[yaml_config]") {
  const Sample s = load(R"(id: "007"
rate: -2.5e-3
count: -42
big: 0x7fffffffffffffff
enabled: true
name: 123
mode: ekf
weights: [1, .5, +2.0e1]
ids: [1, 0o17]
tags: [a, "b c"]
lever: [0.1, -0.2, 3]
ports:
  - path: /dev/ttyS0
  - {path: /dev/ttyS1, baud: 9600}
inner: {b: 4}
)");
  CHECK(s.id == "007");
  CHECK(s.rate == -2.5e-3);
  CHECK(s.count == -42);
  CHECK(s.big == INT64_MAX);
  CHECK(s.enabled);
  CHECK(s.name == "123");  // a plain number is a fine string
  CHECK(s.mode == Mode::ekf);
  CHECK(s.weights == std::vector<double>{1.0, 0.5, 20.0});
  CHECK(s.ids == std::vector<int>{1, 15});
  CHECK(s.tags == std::vector<std::string>{"a", "b c"});
  CHECK(s.lever == std::array<double, 3>{0.1, -0.2, 3.0});
  REQUIRE(s.ports.size() == 2);
  CHECK(s.ports[0].path == "/dev/ttyS0");
  CHECK(s.ports[0].baud == 115200);  // element defaults come from Port{}
  CHECK(s.ports[1].baud == 9600);
  CHECK(s.inner.a == 1.0);
  CHECK(s.inner.b == 4.0);
  CHECK(std::isinf(load("id: x\nrate: -.inf\n").rate));
  CHECK(std::isnan(load("id: x\nrate: .nan\n").rate));
}

TEST_CASE("yaml config: unknown key, with a suggestion when one is close", "[yaml_config]") {
  CHECK(only_error("id: x\nrat: 5\n") == "t.yaml:2:1: rat: unknown key (did you mean 'rate'?)");
  CHECK(only_error("id: x\ninner:\n  b: 1\n  ab: 2\n") ==
        "t.yaml:4:3: inner.ab: unknown key (did you mean 'a'?)");
  // Transposed letters count as one edit.
  CHECK(only_error("id: x\nmdoe: ukf\n") == "t.yaml:2:1: mdoe: unknown key (did you mean 'mode'?)");
  // Nothing close: a small mapping lists what it takes.
  CHECK(only_error("id: x\ninner:\n  zzzzzz: 1\n") ==
        "t.yaml:3:3: inner.zzzzzz: unknown key (expected one of a, b)");
  CHECK(only_error("id: x\nports:\n  - path: p\n    bawd: 1\n") ==
        "t.yaml:4:5: ports[0].bawd: unknown key (did you mean 'baud'?)");
}

TEST_CASE("yaml config: duplicate key", "[yaml_config]") {
  CHECK(only_error("id: x\nrate: 1\ncount: 2\nrate: 3\n") ==
        "t.yaml:4:1: rate: duplicate key (first at line 2:1)");
  CHECK(only_error("id: x\ninner: {a: 1, a: 2}\n") ==
        "t.yaml:2:15: inner.a: duplicate key (first at line 2:9)");
}

TEST_CASE("yaml config: wrong type names what was expected and what was found", "[yaml_config]") {
  CHECK(only_error("id: x\nrate: fast\n") ==
        "t.yaml:2:7: rate: expected number, got string \"fast\"");
  CHECK(only_error("id: x\nrate: \"5\"\n") ==
        "t.yaml:2:7: rate: expected number, got string \"5\"");
  CHECK(only_error("id: x\nrate:\n") == "t.yaml:2:1: rate: expected number, got null");
  CHECK(only_error("id: x\nrate: [1]\n") == "t.yaml:2:7: rate: expected number, got sequence");
  CHECK(only_error("id: x\nrate: inf\n") ==
        "t.yaml:2:7: rate: expected number, got string \"inf\"");
  CHECK(only_error("id: x\ncount: 1.5\n") == "t.yaml:2:8: count: expected integer, got number 1.5");
  CHECK(only_error("id: x\ncount: 3000000000\n") ==
        "t.yaml:2:8: count: integer 3000000000 is out of range [-2147483648, 2147483647]");
  CHECK(only_error("id: x\nbig: 99999999999999999999\n") ==
        "t.yaml:2:6: big: integer 99999999999999999999 does not fit in 64 bits");
  CHECK(only_error("id: x\nenabled: yes\n") ==
        "t.yaml:2:10: enabled: expected bool (true or false), got string \"yes\"");
  CHECK(only_error("id: x\nenabled: 1\n") ==
        "t.yaml:2:10: enabled: expected bool (true or false), got integer 1");
  CHECK(only_error("id: x\nname: {a: 1}\n") == "t.yaml:2:7: name: expected string, got mapping");
  CHECK(only_error("id: x\ninner: 5\n") == "t.yaml:2:8: inner: expected mapping, got integer 5");
  CHECK(only_error("id: x\nweights: 1\n") ==
        "t.yaml:2:10: weights: expected sequence, got integer 1");
  CHECK(only_error("id: x\nweights: [1, x, 3]\n") ==
        "t.yaml:2:14: weights[1]: expected number, got string \"x\"");
  CHECK(only_error("id: x\nlever: [1, 2]\n") ==
        "t.yaml:2:8: lever: expected sequence of 3 numbers, got 2");
  CHECK(only_error("id: x\nports: [5]\n") ==
        "t.yaml:2:9: ports[0]: expected mapping, got integer 5");
  CHECK(only_error("id: x\nmode: ufk\n") ==
        "t.yaml:2:7: mode: expected one of ukf, ekf; got string \"ufk\" (did you mean 'ukf'?)");
  CHECK(only_error("- a\n- b\n") ==
        "t.yaml:1:1: expected a mapping at the top level, got sequence");
}

TEST_CASE("yaml config: a field with an error keeps its previous value", "[yaml_config]") {
  Sample s;
  Diagnostics diagnostics;
  const auto doc = YamlDocument::from_string("id: x\nrate: fast\nweights: [1, x]\n", "t.yaml");
  Binder binder(doc, diagnostics);
  binder.root([&](MapBinder& m) { bind_sample(m, s); });
  CHECK(diagnostics.size() == 2);
  CHECK(s.rate == 100.0);
  CHECK(s.weights == std::vector<double>{1.0});
}

TEST_CASE("yaml config: missing required keys point at the enclosing mapping", "[yaml_config]") {
  CHECK(only_error("rate: 1\n") == "t.yaml:1:1: id: missing required key");
  CHECK(only_error("id: x\nports:\n  - baud: 1\n") ==
        "t.yaml:3:5: ports[0].path: missing required key");
}

namespace {
std::vector<ftimu::ConfigIssue> rate_positive(const Sample& s) {
  if (s.rate > 0) return {};
  return {{"rate", "must be > 0"}};
}
std::vector<ftimu::ConfigIssue> inner_issues(const Sample&) {
  return {{"inner.a", "must be < b"}, {"ports[1].baud", "too slow"}};
}
}  // namespace

TEST_CASE("yaml config: out of range issues are placed at their key", "[yaml_config]") {
  const auto errors = errors_of("id: x\n\nrate:   -1\n", rate_positive);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].to_string() == "t.yaml:3:9: rate: must be > 0");
  CHECK(errors[0].line == 3);
  CHECK(errors[0].col == 9);
  CHECK(errors[0].key_path == "rate");
}

TEST_CASE("yaml config: issues about absent keys point at the nearest present mapping",
          "[yaml_config]") {
  auto errors =
      errors_of("id: x\nports:\n  - path: a\n  - path: b\ninner:\n  b: 3\n", inner_issues);
  REQUIRE(errors.size() == 2);
  CHECK(errors[0].to_string() ==
        "t.yaml:4:5: ports[1].baud: too slow (key absent: built-in default)");
  CHECK(errors[1].to_string() == "t.yaml:5:1: inner.a: must be < b (key absent: built-in default)");
  // No `inner:` at all: the top-level mapping.
  errors = errors_of("# comment\nid: x\n", inner_issues);
  CHECK(errors[0].to_string() == "t.yaml:2:1: inner.a: must be < b (key absent: built-in default)");
}

TEST_CASE("yaml config: syntax errors carry line and column", "[yaml_config]") {
  try {
    YamlDocument::from_string("id: x\nweights: [1, 2\nrate: 3\n", "bad.yaml");
    FAIL("no ConfigError");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    const auto& d = e.diagnostics()[0];
    CHECK(d.file == "bad.yaml");
    CHECK(d.line == 3);
    CHECK(d.col == 5);
    CHECK(std::string(e.what()) == "bad.yaml:3:5: end of sequence flow not found");
  }
  CHECK_THROWS_AS(YamlDocument::from_string("a: 1\n  b: 2\n", "bad.yaml"), ConfigError);
  CHECK_THROWS_WITH(YamlDocument::from_string("a: 1\n---\nb: 2\n", "two.yaml"),
                    "two.yaml:3:1: expected one YAML document, found 2");
}

// Regression (fuzz_config, fuzz/corpus/config/regression-yaml-loadall-endless-loop):
// yaml-cpp 0.7's LoadAll() looped forever, allocating, on a stray ',' after a
// block mapping (jbeder/yaml-cpp#1040); the whole config loader hung.
TEST_CASE("yaml config: a stray comma is an error, not an endless loop", "[yaml_config]") {
  CHECK_THROWS_WITH(YamlDocument::from_string("  a:\n ,\n", "comma.yaml"),
                    "comma.yaml:2:2: not valid YAML: cannot parse from here");
  CHECK_THROWS_WITH(YamlDocument::from_string(",", "comma.yaml"),
                    "comma.yaml:1:1: not valid YAML: cannot parse from here");
  // Empty documents still count as documents, not as a stuck parser.
  CHECK_THROWS_WITH(YamlDocument::from_string("---\n---\n", "two.yaml"),
                    "two.yaml:3:1: expected one YAML document, found 2");
  CHECK(YamlDocument::from_string("", "empty.yaml").root().IsNull());
}

TEST_CASE("yaml config: every error is reported, in file order", "[yaml_config]") {
  const std::string text = R"(rate: fast
inner:
  a: 1
  a: 2
  c: 3
ports:
  - path: p
    baud: 9.6
enabled: maybe
)";
  try {
    load(text);
    FAIL("no ConfigError");
  } catch (const ConfigError& e) {
    const std::string expected =
        "t.yaml:1:1: id: missing required key\n"
        "t.yaml:1:7: rate: expected number, got string \"fast\"\n"
        "t.yaml:4:3: inner.a: duplicate key (first at line 3:3)\n"
        "t.yaml:5:3: inner.c: unknown key (expected one of a, b)\n"
        "t.yaml:8:11: ports[0].baud: expected integer, got number 9.6\n"
        "t.yaml:9:10: enabled: expected bool (true or false), got string \"maybe\"";
    CHECK(std::string(e.what()) == expected);
    CHECK(e.diagnostics().size() == 6);
  }
}

TEST_CASE("yaml config: absent_keys lists the defaults in effect", "[yaml_config]") {
  Sample s;
  Diagnostics diagnostics;
  const auto doc = YamlDocument::from_string("id: x\ninner: {a: 1}\n", "t.yaml");
  Binder binder(doc, diagnostics);
  binder.root([&](MapBinder& m) { bind_sample(m, s); });
  CHECK(diagnostics.empty());
  const auto& absent = binder.absent_keys();
  CHECK(std::find(absent.begin(), absent.end(), "inner.b") != absent.end());
  CHECK(std::find(absent.begin(), absent.end(), "inner.a") == absent.end());
  CHECK(std::find(absent.begin(), absent.end(), "rate") != absent.end());
  CHECK(std::find(absent.begin(), absent.end(), "id") == absent.end());
}

TEST_CASE("yaml config: has() tells presence without consuming the key", "[yaml_config]") {
  Diagnostics diagnostics;
  const auto doc = YamlDocument::from_string("legacy: 1\n", "t.yaml");
  Binder binder(doc, diagnostics);
  bool had = false, lacked = true;
  binder.root([&](MapBinder& m) {
    had = m.has("legacy");
    lacked = m.has("other");
  });
  CHECK(had);
  CHECK_FALSE(lacked);
  REQUIRE(diagnostics.size() == 1);  // still unknown: has() does not bind it
  CHECK(diagnostics.list()[0].to_string() == "t.yaml:1:1: legacy: unknown key");
}

TEST_CASE("yaml config: exceptions from binding code become ConfigError", "[yaml_config]") {
  const auto doc = YamlDocument::from_string("a: 1\n", "t.yaml");
  CHECK_THROWS_WITH(bind_document<int>(
                        doc, [](MapBinder&, int&) { throw std::runtime_error("boom"); },
                        [](const int&) { return std::vector<ftimu::ConfigIssue>{}; }),
                    "t.yaml: internal error: boom");
  CHECK(ConfigError::exit_code == 78);
}
