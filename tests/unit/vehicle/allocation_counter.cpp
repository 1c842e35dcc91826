#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>

// glibc's own allocator entry point; our malloc forwards to it.
extern "C" void* __libc_malloc(std::size_t size) noexcept;

namespace {
std::atomic<std::size_t> g_allocations{0};
// Trivial and zero-initialised: static TLS of the executable, nothing allocated to reach it.
thread_local std::size_t t_allocations = 0;
}  // namespace

namespace fleet::vehicle::test {
std::size_t AllocationCount() { return g_allocations.load(std::memory_order_relaxed); }
std::size_t ThreadAllocationCount() { return t_allocations; }
}  // namespace fleet::vehicle::test

extern "C" void* malloc(std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  return __libc_malloc(size);
}
