#pragma once
// Range checks for configuration structs, collecting a ConfigIssue per violation
// under `prefix.key`. Every check is written as "!(value inside range)" so that NaN,
// which compares false with everything, is always rejected.
#include <string>
#include <vector>

#include "ftimu/core/filter_config.hpp"  // ConfigIssue

namespace ftimu {

// Shortest text that reads back as the same double, so "got 0.05" quotes the user.
std::string shortest_number(double v);

class RangeChecker {
 public:
  RangeChecker(std::vector<ConfigIssue>& issues, const std::string& prefix)
      : issues_(issues), prefix_(prefix.empty() ? prefix : prefix + ".") {}

  void fail(const std::string& key, const std::string& what, double v) {
    issues_.push_back({prefix_ + key, what + ", got " + shortest_number(v)});
  }
  void positive(const std::string& key, double v);
  void non_negative(const std::string& key, double v);
  // lo ≤ v ≤ hi; `range` is how the message writes it, e.g. "[0, 1]".
  void closed(const std::string& key, double v, double lo, double hi, const char* range);
  // lo < v ≤ hi (a rate that must be positive but has a ceiling).
  void left_open(const std::string& key, double v, double lo, double hi, const char* range);
  // v ≤ bound, where the bound is another key (hysteresis pairs, min/max pairs).
  void not_above(const std::string& key, double v, const std::string& other, double bound);

 private:
  std::vector<ConfigIssue>& issues_;
  std::string prefix_;
};

}  // namespace ftimu
