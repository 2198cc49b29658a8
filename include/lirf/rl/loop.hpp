#pragma once
// The generic training loop: environment x agent x reward source. The reward source decides
// what the agent is paid (the environment's own reward, a classifier, an interactive reward
// function); the loop owns episodes, the horizon (a truncation, which bootstraps) and callbacks.
// It never reads success(): ground truth belongs to evaluate().
#include <concepts>
#include <cstdint>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"

namespace lirf {

// A learner the loop can drive (Sac is one).
template <class A, class E>
concept Agent = PolicyFor<A, E> &&
    requires(A& a, const typename E::Observation& o, const typename E::Action& u, Scalar r, Rng& rng) {
      { a.collect_action(o, rng) } -> std::same_as<typename E::Action>;
      a.observe(o, u, r, o, bool{});
      a.train_step(rng);
    };

// reward(env, step, t, last): what the agent is paid for the transition just taken; `t` counts
// steps from 1 in the episode, `last` is true on its final step. Optional: begin_episode(env);
// resume_next(env), true when the next episode is to start from the world as it is (resume())
// instead of env.reset(), as LIRF's Verify-aware training asks after a failed verdict; and the
// agent's begin_episode() (e.g. Sac's correlated exploration noise).
template <class R, class E>
concept RewardSource = Environment<E> &&
    requires(R& r, E& env, const Step<typename E::Observation>& s, int t, bool last) {
      { r.reward(env, s, t, last) } -> std::convertible_to<Scalar>;
    };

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
  auto begin = [&] {
    bool again = false;
    if constexpr (requires { { reward.resume_next(env) } -> std::convertible_to<bool>; })
      again = reward.resume_next(env);
    if constexpr (requires { reward.begin_episode(env); }) reward.begin_episode(env);
    if constexpr (requires { agent.begin_episode(); }) agent.begin_episode();
    return again ? resume(env, rng) : env.reset(rng);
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
