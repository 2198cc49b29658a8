#pragma once
// A Bullet transform as a drawn part's pose (lirf/viz/recording.hpp). Each bundled world lists
// its own parts next to its physics (replay_shapes(), replay_poses()).
#include <btBulletDynamicsCommon.h>

#include "lirf/viz/recording.hpp"

namespace lirf::envs::bullet {

inline viz::Pose to_pose(const btTransform& t) {
  viz::Pose p;
  const btMatrix3x3& m = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.basis[3 * r + c] = float(m[r][c]);
  for (int i = 0; i < 3; ++i) p.origin[i] = float(t.getOrigin()[i]);
  return p;
}

}  // namespace lirf::envs::bullet
