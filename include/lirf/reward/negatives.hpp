#pragma once
// Stage 2 of LIRF (Alg. 1 line 2): roll pi_T^0 out n times and keep the final physical states
// as the actionable negatives N. They are whole states (env.state()), not frames: the IRF will
// restore and interact with them. Some may be successes by accident; N is a label of origin
// ("what the current policy produces"), not of ground truth, and is never checked against it.
//
// Rollouts sample from the policy by default: the IRF must learn to reject what the task
// policy produces while it trains, and that is a stochastic policy. `mode` rolls out its mean
// action (what it does when deployed); `mixed` alternates the two, so that N holds both kinds
// of outcome. On the door, VICE's mode and its samples leave the door in different states, so
// a probe trained on only one kind has not seen the other; neither kind alone kept stage 4 from
// exploiting a fixed probe (docs/results/door_locking.md, section "Negatives").
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

template <ActionableEnvironment Env, class P>
  requires PolicyFor<P, Env>
typename Env::State rollout_final_state(Env& env, P& policy, Rng& rng, bool deterministic = false) {
  RolloutOptions opt;
  opt.deterministic = deterministic;
  rollout(env, policy, rng, opt);
  return env.state();
}

enum class NegativeRollouts { sampled, mode, mixed };

inline const char* enum_name(NegativeRollouts how) {
  switch (how) {
    case NegativeRollouts::sampled: return "sampled";
    case NegativeRollouts::mode: return "mode";
    case NegativeRollouts::mixed: return "mixed";
  }
  return "?";
}

template <ActionableEnvironment Env, class P>
  requires PolicyFor<P, Env>
std::vector<typename Env::State> collect_negatives(Env& env, P& policy, int n, Rng& rng,
                                                   NegativeRollouts how = NegativeRollouts::sampled) {
  require(n > 0, "collect_negatives", "n must be positive", n);
  const int k = static_cast<int>(how);
  require(k >= 0 && k <= 2, "collect_negatives", "how must be a NegativeRollouts", k);
  std::vector<typename Env::State> negatives;
  negatives.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const bool deterministic = how == NegativeRollouts::mode || (how == NegativeRollouts::mixed && i % 2 == 1);
    negatives.push_back(rollout_final_state(env, policy, rng, deterministic));
  }
  return negatives;
}

}  // namespace lirf
