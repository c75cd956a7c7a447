// The persistence windows of eqs. 24-35.
#include "ftimu/core/voter_detail.hpp"

namespace ftimu::detail {

bool Persistence::update(bool cond, std::int64_t t_ns, double window_s) {
  if (!cond) {
    since_ns = -1;
    return false;
  }
  if (since_ns < 0) since_ns = t_ns;
  return t_ns - since_ns >= seconds_to_ns(window_s);
}

}  // namespace ftimu::detail
