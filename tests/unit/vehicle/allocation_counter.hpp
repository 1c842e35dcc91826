#pragma once
/// Counts heap allocations so tests can check that a per-tick path does not allocate.
/// allocation_counter.cpp interposes malloc (glibc), which catches both operator new and
/// Eigen's dynamic matrices (Eigen calls malloc directly).

#include <cstddef>

namespace fleet::vehicle::test {

/// Number of calls to malloc since the program started.
std::size_t AllocationCount();

/// Number of calls to malloc made by the calling thread: what a path run on that thread costs,
/// whatever other threads (Fast DDS's discovery and event threads) do meanwhile.
std::size_t ThreadAllocationCount();

}  // namespace fleet::vehicle::test
