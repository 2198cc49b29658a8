// pendulum_sac: trains SAC on Pendulum-v1 from a seed, writes the learning curve as CSV and
// prints the final mean deterministic return over 10 episodes.
//   pendulum_sac [--seed N] [--steps N] [--csv PATH]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "lirf/envs/pendulum.hpp"
#include "lirf/core.hpp"

int main(int argc, char** argv) {
  long seed = 1, steps = 15000;
  std::string csv = "pendulum_sac.csv";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seed")) seed = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--steps")) steps = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--csv")) csv = argv[i + 1];
    else { std::fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
  }
  using Agent = lirf::Sac<3, 1, lirf::Mlp<3, 64, 64, 2>, lirf::Mlp<4, 64, 64, 1>>;
  lirf::SacConfig cfg;
  cfg.actor_lr = cfg.critic_lr = cfg.alpha_lr = 1e-3;
  cfg.batch_size = 100;
  cfg.buffer_size = steps;
  lirf::Rng rng(static_cast<std::uint64_t>(seed));
  lirf::Pendulum env, eval_env;
  Agent agent(cfg, rng);
  lirf::EnvReward reward;
  std::ofstream out(csv);
  out << "step,episode,train_return,eval_return\n";
  lirf::Rng eval_rng(static_cast<std::uint64_t>(seed) + 1000);
  lirf::train(env, agent, reward, steps, rng, [&](const lirf::EpisodeInfo& e) {
    double ev = NAN;
    if (e.episode % 5 == 0) ev = lirf::evaluate(eval_env, agent, 3, eval_rng).mean_return;
    out << e.step << ',' << e.episode << ',' << e.ret << ',' << ev << '\n';
    if (e.episode % 10 == 0) std::fprintf(stderr, "step %ld episode %ld return %.1f eval %.1f\n", e.step, e.episode, e.ret, ev);
  });
  lirf::Rng final_rng(static_cast<std::uint64_t>(seed) + 2000);
  const auto ev = lirf::evaluate(eval_env, agent, 10, final_rng);
  std::printf("pendulum_sac seed=%ld steps=%ld final_return=%.1f\n", seed, steps, ev.mean_return);
}
