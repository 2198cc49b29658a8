#pragma once
// The memory bound that sizes are checked against before anything is allocated: a replay
// buffer, a classifier's frame buffers, a batch, a checkpoint read whole into memory. A size
// whose bytes exceed the machine's physical memory cannot be held at all (and one that only fits
// with swap would thrash: these buffers are read at random), so it is refused up front as a
// lirf::Error naming the field instead of dying later as std::bad_alloc or taking the machine.
// Sizes below the bound may still fail if other processes hold the memory; that is an ordinary
// out-of-memory, not an impossible configuration.
#include <unistd.h>

#include <cstdint>
#include <limits>
#include <string>

#include "lirf/core/error.hpp"

namespace lirf {

// Bytes of physical memory (sysconf), or 2^40 where the system does not say.
inline std::uint64_t physical_memory_bytes() {
  static const std::uint64_t bytes = [] {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page <= 0) return std::uint64_t{1} << 40;
    const auto p = static_cast<std::uint64_t>(pages), s = static_cast<std::uint64_t>(page);
    return p > std::numeric_limits<std::uint64_t>::max() / s ? std::numeric_limits<std::uint64_t>::max() : p * s;
  }();
  return bytes;
}

// count * each + extra, saturating at the largest uint64 instead of wrapping.
inline std::uint64_t bytes_of(std::uint64_t count, std::uint64_t each, std::uint64_t extra = 0) {
  constexpr std::uint64_t top = std::numeric_limits<std::uint64_t>::max();
  if (each != 0 && count > top / each) return top;
  const std::uint64_t b = count * each;
  return b > top - extra ? top : b + extra;
}

// Throws lirf::Error(where, "<field> of <count> x <each> bytes (+ <extra> bytes) needs N bytes,
// more than this machine's physical memory of M bytes", count) unless it fits. `extra` is memory
// the same object needs besides (another buffer of the same learner, say).
inline void require_fits_in_memory(std::uint64_t count, std::uint64_t each, const char* where, const std::string& field,
                                   std::uint64_t extra = 0) {
  const std::uint64_t need = bytes_of(count, each, extra);
  const std::uint64_t have = physical_memory_bytes();
  if (need <= have) return;
  const std::string need_text = need == std::numeric_limits<std::uint64_t>::max() ? "more than 2^64" : std::to_string(need);
  throw Error(where,
              field + " of " + std::to_string(count) + " x " + std::to_string(each) + " bytes" +
                  (extra != 0 ? " (+ " + std::to_string(extra) + " bytes besides)" : std::string()) + " needs " +
                  need_text + " bytes, more than this machine's physical memory of " + std::to_string(have) + " bytes",
              std::to_string(count));
}

}  // namespace lirf
