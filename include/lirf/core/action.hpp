#pragma once
// clip_action: the action contract of every lirf world (see Environment in concepts.hpp) in one
// place, for the bundled worlds and for yours. Actions live in [-1, 1]^N: a component outside is
// clipped, because keeping in range is a policy's business and exploration noise may step out;
// a NaN or an infinity is a caller bug and throws lirf::Error, naming the component, because
// clipping it would hide the bug (std::clamp of a NaN is a NaN).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

// `where` names the caller in the error ("DoorLock::step"); `names` names each component.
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

}  // namespace lirf
