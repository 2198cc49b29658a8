#pragma once
// evaluate(): mean return and success rate of a policy over whole episodes. Success is ground
// truth and is read here only, at the end of each evaluation episode.
//
// An optional on_end(env, episode) runs after each episode's last step, before the next reset,
// so a caller can inspect the world where the policy left it (e.g. count hidden-state outcomes)
// on the very episodes the success rate counts. It must not draw from rng or change the world;
// it is handed the world const to say so.
#include <cmath>
#include <concepts>
#include <limits>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

struct Evaluation {
  double mean_return = 0;
  double success_rate = std::numeric_limits<double>::quiet_NaN();  // NaN if the world has no success()
  std::vector<double> returns;
};

// What on_end is told about the episode that just ended.
struct EvaluationEpisode {
  int index = 0;       // 0-based
  int steps = 0;       // steps taken (fewer than the horizon if it ended terminal)
  double ret = 0;      // its return
};

struct NoEpisodeEnd {
  template <class Env>
  void operator()(const Env&, const EvaluationEpisode&) const {}
};

template <Environment Env, class P, class OnEnd = NoEpisodeEnd>
  requires PolicyFor<P, Env> && std::invocable<OnEnd&, const Env&, const EvaluationEpisode&>
Evaluation evaluate(Env& env, P& policy, int episodes, Rng& rng, bool deterministic = true, OnEnd on_end = {}) {
  require(episodes > 0, "evaluate", "episodes must be positive", episodes);
  Evaluation ev;
  ev.returns.reserve(static_cast<std::size_t>(episodes));
  int successes = 0;
  RolloutOptions opt;
  opt.deterministic = deterministic;
  for (int e = 0; e < episodes; ++e) {
    const RolloutResult r = rollout(env, policy, rng, opt, Ignore{}, [&](const Env& world, const RolloutResult& end) {
      if constexpr (ActionableEnvironment<Env>) successes += world.success() ? 1 : 0;
      const EvaluationEpisode ep{e, end.steps, end.ret};
      on_end(world, ep);
    });
    ev.returns.push_back(r.ret);
    ev.mean_return += r.ret / episodes;
  }
  if constexpr (ActionableEnvironment<Env>) ev.success_rate = double(successes) / episodes;
  return ev;
}

}  // namespace lirf
