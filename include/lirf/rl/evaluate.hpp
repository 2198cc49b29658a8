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
  for (int e = 0; e < episodes; ++e) {
    if constexpr (requires { policy.begin_episode(); }) policy.begin_episode();
    auto obs = env.reset(rng);
    EvaluationEpisode ep{e, 0, 0.0};
    while (ep.steps < Env::horizon) {
      auto s = env.step(policy.act(obs, rng, deterministic));
      ++ep.steps;
      ep.ret += s.reward;
      obs = s.observation;
      if (s.terminal) break;
    }
    if constexpr (ActionableEnvironment<Env>) successes += env.success() ? 1 : 0;
    on_end(std::as_const(env), std::as_const(ep));
    ev.returns.push_back(ep.ret);
    ev.mean_return += ep.ret / episodes;
  }
  if constexpr (ActionableEnvironment<Env>) ev.success_rate = double(successes) / episodes;
  return ev;
}

}  // namespace lirf
