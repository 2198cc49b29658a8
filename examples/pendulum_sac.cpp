// pendulum_sac: trains SAC on Pendulum-v1 from a seed, writes the learning curve as CSV and
// prints the final mean deterministic return over 10 episodes.
//   pendulum_sac [--seed N] [--steps N] [--csv PATH]   (--help lists them)
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "lirf/core.hpp"
#include "lirf/envs/pendulum.hpp"
#include "lirf/io/cli.hpp"
#include "lirf/io/csv.hpp"

int main(int argc, char** argv) {
  return lirf::run_program("pendulum_sac", [&]() -> int {
    std::uint64_t seed = 1;
    long steps = 15000;
    std::string csv = "pendulum_sac.csv";
    lirf::CommandLine cli("pendulum_sac", "SAC on Pendulum-v1: the learning curve as CSV, the final return");
    cli.option("--seed", seed, "the run's seed", lirf::at_least<std::uint64_t>(0));
    // The replay buffer holds every step, so the budget bounds its memory too (10^7: 360 MB).
    cli.option("--steps", steps, "environment steps of training", lirf::within(1L, 10'000'000L));
    cli.option("--csv", csv, "the learning curve: step, episode, train_return, eval_return");
    if (!cli.parse(argc, argv)) return 0;

    using Agent = lirf::Sac<3, 1, lirf::Mlp<3, 64, 64, 2>, lirf::Mlp<4, 64, 64, 1>>;
    lirf::SacConfig cfg;
    cfg.actor_lr = cfg.critic_lr = cfg.alpha_lr = 1e-3;
    cfg.batch_size = 100;
    cfg.buffer_size = steps;
    lirf::Rng rng(seed);
    lirf::Pendulum env, eval_env;
    Agent agent(cfg, rng);
    lirf::EnvReward reward;
    // Opened before training: a path that cannot be written is an error naming it, now.
    lirf::CsvWriter out(csv, {"step", "episode", "train_return", "eval_return"});
    lirf::Rng eval_rng(seed + 1000);
    lirf::train(env, agent, reward, steps, rng, [&](const lirf::EpisodeInfo& e) {
      double ev = NAN;
      if (e.episode % 5 == 0) ev = lirf::evaluate(eval_env, agent, 3, eval_rng).mean_return;
      out.row(e.step, e.episode, e.ret, ev);
      if (e.episode % 10 == 0)
        std::fprintf(stderr, "step %ld episode %ld return %.1f eval %.1f\n", e.step, e.episode, e.ret, ev);
    });
    lirf::Rng final_rng(seed + 2000);
    const auto ev = lirf::evaluate(eval_env, agent, 10, final_rng);
    std::printf("pendulum_sac seed=%llu steps=%ld final_return=%.1f\n", static_cast<unsigned long long>(seed),
                steps, ev.mean_return);
    return 0;
  });
}
