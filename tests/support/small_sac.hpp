#pragma once
// The benchmark's small SAC setup (RLtools' Pendulum): 2 x 64 networks, batch 100, lr 1e-3.
#include "lirf/rl/sac.hpp"

namespace lirf_test {
using SmallSac = lirf::Sac<3, 1, lirf::Mlp<3, 64, 64, 2>, lirf::Mlp<4, 64, 64, 1>>;
inline lirf::SacConfig small_config() {
  lirf::SacConfig c;
  c.actor_lr = c.critic_lr = c.alpha_lr = 1e-3;
  c.batch_size = 100;
  c.buffer_size = 10000;
  c.learning_starts = 100;
  return c;
}
}  // namespace lirf_test
