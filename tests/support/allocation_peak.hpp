#pragma once
// The largest single request to the global operator new since the last reset, for tests that
// prove a call never allocates in proportion to a size it was merely told about (a checkpoint
// header, a file's apparent size). Link allocation_peak.cpp: it replaces operator new. While a
// cap is set, any larger request throws std::bad_alloc before reaching malloc, so a test of
// unfixed code fails cleanly instead of taking the machine's memory.
//
// Eigen's matrices come from malloc directly and are not seen here (std::vector and
// std::string buffers are).
#include <cstddef>

std::size_t largest_allocation();  // bytes, since reset_largest_allocation()
void reset_largest_allocation();

// Caps single allocations at `bytes` for the lifetime of the guard (0: no cap).
struct AllocationCap {
  explicit AllocationCap(std::size_t bytes);
  ~AllocationCap();
  AllocationCap(const AllocationCap&) = delete;
  AllocationCap& operator=(const AllocationCap&) = delete;

 private:
  std::size_t saved_;
};
