// sac_pendulum: the public RLtools SAC Pendulum benchmark setup. 10,000 environment steps,
// 100 uniform-random warm-up steps, replay 10,000, batch 100, actor and critics 2 x 64 ReLU,
// one critic + actor + alpha update per step, gamma 0.99, tau 0.005, Adam lr 1e-3.
// Prints the training time (no evaluation inside), the final mean deterministic return over
// 10 episodes and the peak resident memory.
//   sac_pendulum [--seed N] [--steps N]   (--help lists them)
#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <cstdio>

#include "lirf/core.hpp"
#include "lirf/envs/pendulum.hpp"
#include "lirf/io/cli.hpp"
#include "peak.hpp"

int main(int argc, char** argv) {
  return lirf::run_program("sac_pendulum", [&]() -> int {
    std::uint64_t seed = 1;
    long steps = 10000;
    lirf::CommandLine cli("sac_pendulum",
                          "RLtools' public SAC Pendulum benchmark: training time, final return, peak RSS");
    cli.option("--seed", seed, "the run's seed", lirf::at_least<std::uint64_t>(0));
    cli.option("--steps", steps, "environment steps of training", lirf::within(1L, 100'000'000L));
    if (!cli.parse(argc, argv)) return 0;
    using Agent = lirf::Sac<3, 1, lirf::Mlp<3, 64, 64, 2>, lirf::Mlp<4, 64, 64, 1>>;
    lirf::SacConfig cfg;
    cfg.actor_lr = cfg.critic_lr = cfg.alpha_lr = 1e-3;
    cfg.batch_size = 100;
    cfg.buffer_size = 10000;
    cfg.learning_starts = 100;
    const auto peak = lirf::bench::measure_fma_peak();
    lirf::Rng rng(seed);
    lirf::Pendulum env;
    Agent agent(cfg, rng);
    lirf::EnvReward reward;
    const auto t0 = std::chrono::steady_clock::now();
    lirf::train(env, agent, reward, steps, rng);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    lirf::Rng eval_rng(seed + 1000);
    const auto ev = lirf::evaluate(env, agent, 10, eval_rng);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double updates = double(agent.stats().updates);
    // The updates' dense arithmetic over the whole training time (the world's steps included).
    const double gflops = updates * lirf::bench::sac_update_flops<Agent>(double(cfg.batch_size)) / seconds * 1e-9;
    std::printf("updates=%.0f steps=%ld fma_peak_gflops=%.1f width=%d\n", updates, steps, peak.gflops, peak.width);
    std::printf("sac_pendulum seconds=%.3f final_return=%.1f peak_rss_mb=%.1f seed=%llu gflops=%.1f peak_fraction=%.2f\n",
                seconds, ev.mean_return, ru.ru_maxrss / 1024.0, static_cast<unsigned long long>(seed), gflops,
                gflops / peak.gflops);
    return 0;
  });
}
