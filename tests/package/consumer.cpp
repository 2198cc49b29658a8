// Trains SAC for a few hundred steps on Pendulum through the installed headers.
#include <cstdio>

#include <lirf/envs/pendulum.hpp>
#include <lirf/lirf.hpp>

int main() {
  lirf::Rng rng(1);
  lirf::SacConfig cfg;
  cfg.batch_size = 32;
  cfg.buffer_size = 1000;
  lirf::Sac<3, 1, lirf::Mlp<3, 16, 2>, lirf::Mlp<4, 16, 1>> sac(cfg, rng);
  lirf::Pendulum env;
  lirf::EnvReward reward;
  lirf::train(env, sac, reward, 300, rng);
  std::printf("consumer updates=%lld\n", static_cast<long long>(sac.stats().updates));
  return sac.stats().updates == 200 ? 0 : 1;
}
