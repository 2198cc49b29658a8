#include "allocation_peak.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// GCC sees through the replacement and pairs malloc/free against new/delete; they do match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<std::size_t> g_largest{0};
std::atomic<std::size_t> g_cap{0};
}  // namespace

std::size_t largest_allocation() { return g_largest.load(); }
void reset_largest_allocation() { g_largest.store(0); }

AllocationCap::AllocationCap(std::size_t bytes) : saved_(g_cap.exchange(bytes)) {}
AllocationCap::~AllocationCap() { g_cap.store(saved_); }

void* operator new(std::size_t n) {
  std::size_t seen = g_largest.load();
  while (n > seen && !g_largest.compare_exchange_weak(seen, n)) {
  }
  const std::size_t cap = g_cap.load();
  if (cap != 0 && n > cap) throw std::bad_alloc();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
