#pragma once
// ScrewValveExpert: the valve's scripted task controller.
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/valve/gait.hpp"
#include "lirf/envs/bullet/valve/world.hpp"

namespace lirf::envs {

// The scripted task controller (GAIfO's demonstrator): the clockwise gait, open loop, with a
// little Gaussian noise on the targets so that demonstrations vary. It needs no privileged
// state: the gait tightens the valve from any start angle within the horizon.
class ScrewValveExpert {
 public:
  using World = ScrewValve;
  using Action = World::Action;
  explicit ScrewValveExpert(double noise = 0.03) : noise_(noise) {}

  void begin_episode() { t_ = 0; }
  Action act(const World&, Rng& rng) {
    Action a = ScrewValveGait::action(t_++, +1);
    if (noise_ > 0)
      for (int j = 0; j < World::num_joints; ++j) a[j] += Scalar(noise_ * rng.normal());
    return a;
  }

 private:
  double noise_;
  int t_ = 0;
};

}  // namespace lirf::envs
