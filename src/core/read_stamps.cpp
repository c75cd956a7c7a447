#include "ftimu/core/read_stamps.hpp"

#include <algorithm>

namespace ftimu {

ReadStamps stamp_read(std::span<ReadSample> chunk, std::int64_t read_ns, std::int64_t last_ns,
                      std::int64_t max_span_ns) {
  ReadStamps out;
  out.last_ns = last_ns;
  if (chunk.empty()) return out;
  const std::uint64_t newest = chunk.back().device_time_us;
  bool usable = true;
  for (std::size_t k = 1; k < chunk.size(); ++k)
    usable = usable && chunk[k].device_time_us > chunk[k - 1].device_time_us;
  usable = usable &&
           static_cast<std::int64_t>(newest - chunk.front().device_time_us) * 1000 < max_span_ns;
  out.device_times_used = usable && chunk.size() > 1;
  constexpr std::int64_t kMinStepNs =
      1000;  // the filter drops a sample whose time does not advance
  for (ReadSample& s : chunk) {
    const std::int64_t back =
        usable ? static_cast<std::int64_t>(newest - s.device_time_us) * 1000 : 0;
    std::int64_t t = read_ns - back;
    if (t < out.last_ns + kMinStepNs) {
      t = out.last_ns + kMinStepNs;
      ++out.clamped;
    }
    s.sample.t_ns = t;
    out.last_ns = t;
  }
  return out;
}

}  // namespace ftimu
