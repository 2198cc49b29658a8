#pragma once
// Small helpers shared by the bundled worlds' action primitives: scaling an action component
// onto a physical range. (Checking and clipping actions is lirf::clip_action, in
// lirf/core/action.hpp; body states and their capture live in world.hpp.)
#include "lirf/core/action.hpp"
#include "lirf/core/types.hpp"

namespace lirf::envs {

// Maps an action component in [-1, 1] linearly onto [lo, hi].
inline double to_range(Scalar a, double lo, double hi) { return lo + (hi - lo) * 0.5 * (a + 1.0); }

}  // namespace lirf::envs
