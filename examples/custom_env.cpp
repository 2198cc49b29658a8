// custom_env: the README's example — a user-defined world trained with SAC.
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

int main() {
  lirf::Rng rng(1);                   // one explicit random source: same seed, same numbers
  Reach env;
  lirf::Sac<2, 2> sac(lirf::SacConfig{}, rng);  // paper defaults: 3 x 128 ReLU, lr 3e-4, batch 256
  lirf::EnvReward reward;             // or a classifier / interactive reward source
  lirf::train(env, sac, reward, 5000, rng);
  auto ev = lirf::evaluate(env, sac, 10, rng);
  std::printf("mean return %.2f\n", ev.mean_return);
}
