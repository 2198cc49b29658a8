#pragma once
// evaluate(): mean return and success rate of a policy over whole episodes. Success is ground
// truth and is read here only, at the end of each evaluation episode.
#include <cmath>
#include <limits>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"

namespace lirf {

struct Evaluation {
  double mean_return = 0;
  double success_rate = std::numeric_limits<double>::quiet_NaN();  // NaN if the world has no success()
  std::vector<double> returns;
};

template <Environment Env, class P>
  requires PolicyFor<P, Env>
Evaluation evaluate(Env& env, P& policy, int episodes, Rng& rng, bool deterministic = true) {
  require(episodes > 0, "evaluate", "episodes must be positive", episodes);
  Evaluation ev;
  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    if constexpr (requires { policy.begin_episode(); }) policy.begin_episode();
    auto obs = env.reset(rng);
    double ret = 0;
    for (int t = 0; t < Env::horizon; ++t) {
      auto s = env.step(policy.act(obs, rng, deterministic));
      ret += s.reward;
      obs = s.observation;
      if (s.terminal) break;
    }
    if constexpr (ActionableEnvironment<Env>) successes += env.success() ? 1 : 0;
    ev.returns.push_back(ret);
    ev.mean_return += ret / episodes;
  }
  if constexpr (ActionableEnvironment<Env>) ev.success_rate = double(successes) / episodes;
  return ev;
}

}  // namespace lirf
