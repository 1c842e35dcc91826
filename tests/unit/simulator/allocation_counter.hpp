#pragma once
// Counts heap allocations of the whole test binary by replacing the global operator new.
// Include from exactly ONE translation unit per executable (the replacement is a definition).

#include <cstddef>
#include <cstdlib>
#include <new>

namespace fleet::sim::testing {
inline std::size_t allocation_count = 0;
}  // namespace fleet::sim::testing

void* operator new(std::size_t size) {
  ++fleet::sim::testing::allocation_count;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
