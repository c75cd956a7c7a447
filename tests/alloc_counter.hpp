// Counts heap allocations made through global operator new (defined in
// alloc_counter.cpp, which replaces it for the whole test binary).
#pragma once

#include <cstdint>

namespace ftimu::test {
std::uint64_t allocation_count();
}  // namespace ftimu::test
