#include "ftimu/core/range_check.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ftimu {

std::string shortest_number(double v) {
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v || std::isnan(v)) break;
  }
  return buf;
}

void RangeChecker::positive(const std::string& key, double v) {
  if (!(v > 0.0 && std::isfinite(v))) fail(key, "must be > 0 and finite", v);
}

void RangeChecker::non_negative(const std::string& key, double v) {
  if (!(v >= 0.0 && std::isfinite(v))) fail(key, "must be >= 0 and finite", v);
}

void RangeChecker::closed(const std::string& key, double v, double lo, double hi,
                          const char* range) {
  if (!(v >= lo && v <= hi)) fail(key, std::string("must be in ") + range, v);
}

void RangeChecker::left_open(const std::string& key, double v, double lo, double hi,
                             const char* range) {
  if (!(v > lo && v <= hi)) fail(key, std::string("must be in ") + range, v);
}

void RangeChecker::not_above(const std::string& key, double v, const std::string& other,
                             double bound) {
  if (v > bound)
    fail(key, "must be <= " + prefix_ + other + " (" + shortest_number(bound) + ")", v);
}

}  // namespace ftimu
