#pragma once
// DoorLockScriptedProbe: the door's scripted probe, the paper's "Manual IRF" baseline.
#include <algorithm>

#include "lirf/core/concepts.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/door/world.hpp"

namespace lirf::envs {

// The "Manual IRF" baseline: from the probe's observation alone, reach the pull handle, grip
// it and pull straight back. A locked door stays shut; an unlocked one swings open.
class DoorLockScriptedProbe {
 public:
  using Observation = DoorLock::Probe::Observation;
  using Action = DoorLock::Probe::Action;
  Action act(const Observation& o, Rng& /*rng*/, bool /*deterministic*/) const {
    Action a = Action::Zero();
    const Vec<3> hand = o.head<3>();
    const Vec<3> handle = o.segment<3>(12);
    if (o[6] > Scalar(0.5)) {  // holding: pull
      a[1] = -1;
      a[4] = 1;
      return a;
    }
    const Vec<3> v = (handle - hand) / (DoorSpec::max_speed * DoorSpec::control_dt);
    for (int i = 0; i < 3; ++i) a[i] = std::clamp(v[i], Scalar(-1), Scalar(1));
    a[4] = (handle - hand).norm() < Scalar(0.02) ? 1 : -1;
    return a;
  }
};

static_assert(Policy<DoorLockScriptedProbe, DoorLock::Probe::Observation, DoorLock::Probe::Action>);

}  // namespace lirf::envs
