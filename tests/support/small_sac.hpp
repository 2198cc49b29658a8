#pragma once
// The benchmark's small SAC setup (RLtools' Pendulum): 2 x 64 networks, batch 100, lr 1e-3;
// with white exploration noise (SAC's), AR(1) noise or pink-like noise.
#include "lirf/rl/sac.hpp"

namespace lirf_test {
template <class Noise>
using SmallSacWith = lirf::Sac<3, 1, lirf::Mlp<3, 64, 64, 2>, lirf::Mlp<4, 64, 64, 1>, Noise>;
using SmallSac = SmallSacWith<lirf::WhiteNoise<1>>;
using RedSac = SmallSacWith<lirf::Ar1Noise<1>>;
using PinkSac = SmallSacWith<lirf::PinkLikeNoise<1>>;
// SmallSac's settings, with the noise's parameters for RedSac or PinkSac.
template <class NoiseConfig = lirf::WhiteNoiseConfig>
lirf::BasicSacConfig<NoiseConfig> small_config(const NoiseConfig& noise = {}) {
  lirf::BasicSacConfig<NoiseConfig> c;
  c.actor_lr = c.critic_lr = c.alpha_lr = 1e-3;
  c.batch_size = 100;
  c.buffer_size = 10000;
  c.learning_starts = 100;
  c.noise = noise;
  return c;
}
}  // namespace lirf_test
