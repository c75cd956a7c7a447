// Numbers appended to text as the logs write them, with std::to_chars: the C++
// standard defines to_chars(..., fmt, precision) as printf's conversion of the same
// precision in the C locale, so the output is byte for byte what "%.9g", "%.6f" and
// "%d" wrote, without the format-string parsing that was a third of a replay's time
// (issue 21: snprintf 35 % of ftimu-replay --mode duplex).
#pragma once

#include <charconv>
#include <cstdint>
#include <string>

namespace ftimu::io {

// printf("%.{precision}g", v)
inline void append_general(std::string& out, double v, int precision) {
  char buf[48];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
  out.append(buf, r.ptr);
}

// printf("%.{precision}f", v), precision ≤ 17 (any finite double: ≤ 309 integer digits)
inline void append_fixed(std::string& out, double v, int precision) {
  char buf[352];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, precision);
  out.append(buf, r.ptr);
}

// printf("%d", v) and printf("%llu", v)
inline void append_integer(std::string& out, long long v) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

}  // namespace ftimu::io
