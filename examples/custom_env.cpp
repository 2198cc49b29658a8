// custom_env: the README's example — a user-defined world trained with SAC.
#include <cstdint>
#include <cstdio>

#include <lirf/lirf.hpp>

struct Reach {                        // move a point to the origin
  using Observation = lirf::Vec<2>;
  using Action = lirf::Vec<2>;        // actions live in [-1, 1]
  static constexpr int horizon = 50;  // the loop truncates here (and bootstraps)
  Observation x;
  Observation reset(lirf::Rng& rng) { x = {float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))}; return x; }
  lirf::Step<Observation> step(const Action& a) { x += 0.1f * a; return {x, -x.norm(), false}; }
  Observation observe() const { return x; }
};
static_assert(lirf::Environment<Reach>);

int main(int argc, char** argv) {
  return lirf::run_program("custom_env", [&] {  // any error: one line on stderr, exit status 1
    std::uint64_t seed = 1;
    long steps = 5000;
    lirf::CommandLine cli("custom_env", "a user-defined world trained with SAC");
    cli.option("--seed", seed, "the one random source's seed", lirf::at_least<std::uint64_t>(0));
    cli.option("--steps", steps, "environment steps of training", lirf::within(1L, 1'000'000L));
    if (!cli.parse(argc, argv)) return 0;  // --help; anything unknown or out of range throws
    lirf::Rng rng(seed);                  // one explicit random source: same seed, same numbers
    Reach env;
    lirf::Sac<2, 2> sac(lirf::SacConfig{}, rng);  // paper defaults: 3 x 128 ReLU, lr 3e-4, batch 256
    lirf::EnvReward reward;               // or a classifier / interactive reward source
    lirf::train(env, sac, reward, steps, rng);
    auto ev = lirf::evaluate(env, sac, 10, rng);
    std::printf("mean return %.2f\n", ev.mean_return);
    return 0;
  });
}
