#pragma once
// Counts heap allocations per thread (operator new replaced in alloc_count.cpp), so
// tests and `microsim timing` can show that the haptic thread allocates nothing after
// start. Reading the count is noexcept and allocation-free.
#include <cstdint>

namespace microsim {

uint64_t threadAllocations() noexcept;

}  // namespace microsim
