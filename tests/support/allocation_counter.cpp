#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// GCC sees through the replacement and pairs malloc/free against new/delete; they do match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace { std::atomic<long> g_allocations{0}; }

long heap_allocations() { return g_allocations.load(); }

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
