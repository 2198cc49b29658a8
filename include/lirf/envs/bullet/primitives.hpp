#pragma once
// Small helpers shared by the weighted-blocks and screw-valve worlds: checking, clipping and
// scaling actions. (Body states and their capture live in world.hpp.)
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"

namespace lirf::envs {

// Actions live in [-1, 1]^N: a component outside is clipped (a policy's business), a NaN or an
// infinity is a caller bug and throws, naming the component.
template <int N>
Vec<N> clip_action(const Vec<N>& a, const char* where, const std::array<const char*, N>& names) {
  Vec<N> c;
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(a[i]))
      throw Error(where, "action[" + std::to_string(i) + "] (" + names[i] + ") must be finite",
                  to_text(a[i]));
    c[i] = std::clamp(a[i], Scalar(-1), Scalar(1));
  }
  return c;
}

// Maps an action component in [-1, 1] linearly onto [lo, hi].
inline double to_range(Scalar a, double lo, double hi) { return lo + (hi - lo) * 0.5 * (a + 1.0); }

}  // namespace lirf::envs
