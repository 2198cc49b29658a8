#pragma once
// The generic training loop: environment x agent x reward source. The reward source decides
// what the agent is paid (the environment's own reward, a classifier, an interactive reward
// function); the loop owns episodes, the horizon (a truncation, which bootstraps) and callbacks.
// It never reads success(): ground truth belongs to evaluate(). Agent and RewardSource, with
// the reward source's optional hooks, are declared in core/extension.hpp. An episode begins as
// a rollout's does (start_episode, rollout.hpp); the loop itself is not a rollout, because its
// budget is counted in steps across episodes and the agent learns after every step.
#include <concepts>
#include <cstdint>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/extension.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

// Pays what the environment pays.
struct EnvReward {
  template <class E>
  Scalar reward(E&, const Step<typename E::Observation>& s, int, bool) const { return s.reward; }
};

struct EpisodeInfo {
  long episode = 0;     // episodes finished so far, this one included
  long step = 0;        // environment steps so far
  double ret = 0;       // sum of the paid rewards
  double env_ret = 0;   // sum of the environment's own rewards
  int length = 0;
};

struct NoCallback {
  void operator()(const EpisodeInfo&) const {}
};

// Runs `steps` environment steps. on_episode(info) after each episode; on_step(step) after each
// step (for periodic evaluation and logging; it may use its own Rng).
template <Environment Env, Agent<Env> A, RewardSource<Env> R, class OnEpisode = NoCallback,
          class OnStep = NoCallback>
void train(Env& env, A& agent, R& reward, long steps, Rng& rng, OnEpisode&& on_episode = {},
           OnStep&& on_step = {}) {
  require(steps >= 0, "train", "steps must be >= 0", steps);
  EpisodeInfo info;
  // The reward source's hooks, then the agent's, then reset or resume (extension.hpp).
  auto begin = [&] {
    const bool again = resume_next(reward, env);
    begin_episode(reward, env);
    return start_episode(env, agent, rng, again ? EpisodeStart::resume : EpisodeStart::reset);
  };
  auto obs = begin();
  int t = 0;
  for (long step = 1; step <= steps; ++step) {
    const auto a = agent.collect_action(obs, rng);
    const auto s = env.step(a);
    ++t;
    const bool last = s.terminal || t >= Env::horizon;
    const Scalar r = reward.reward(env, s, t, last);
    agent.observe(obs, a, r, s.observation, s.terminal);
    agent.train_step(rng);
    info.ret += r;
    info.env_ret += s.reward;
    obs = s.observation;
    if constexpr (std::invocable<OnStep, long>) on_step(step);
    if (last) {
      ++info.episode;
      info.step = step;
      info.length = t;
      on_episode(static_cast<const EpisodeInfo&>(info));
      info.ret = info.env_ret = 0;
      t = 0;
      obs = begin();
    }
  }
}

}  // namespace lirf
