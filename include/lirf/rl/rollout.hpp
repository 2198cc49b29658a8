#pragma once
// rollout(): one episode of a policy acting in a world, nothing learning. It is the one loop
// behind every acting-only episode in lirf: evaluation (evaluate.hpp), the negatives' rollouts
// of pi_T^0, the probe's run (probe.hpp), LIRF+Verify's re-performs, GAIfO's demonstrations.
// Modelled on Stable-Baselines3's collect_rollouts: begin the episode, step to the horizon or a
// terminal step, call back after each step and at the end.
//
// The episode begins with the policy's begin_episode() hook, then env.reset(rng), or, with
// EpisodeStart::resume, lirf::resume(env, rng): the world as it is (LIRF+Verify's re-perform).
// on_step(RolloutStep) is called once the episode has begun (t = 0, the start observation) and
// after each step; on_end(env, result) once after the last step, with the world where the
// policy left it (const: a callback looks, it does not move the world). Neither may draw from
// rng if the caller wants the same episode with and without it.
//
// The training loop (loop.hpp) is not a rollout: its budget is counted in steps across
// episodes, it acts through collect_action and learns after every step. It begins its episodes
// with the same start_episode().
#include <concepts>
#include <utility>

#include "lirf/core/concepts.hpp"
#include "lirf/core/extension.hpp"

namespace lirf {

enum class EpisodeStart { reset, resume };

struct RolloutOptions {
  EpisodeStart start = EpisodeStart::reset;
  bool deterministic = true;  // the policy acts by its mode
};

// What on_step is told: the observation now, after step t (t = 0: the start observation).
template <Environment Env>
struct RolloutStep {
  int t = 0;
  const typename Env::Observation& observation;
  Scalar reward = 0;  // the world's reward for step t (0 at t = 0)
  bool terminal = false;
};

struct RolloutResult {
  int steps = 0;          // steps taken: the horizon, or fewer if a step was terminal
  double ret = 0;         // sum of the world's rewards
  bool terminal = false;  // whether the last step was terminal
};

// A callback that does nothing.
struct Ignore {
  template <class... Args>
  void operator()(const Args&...) const {}
};

// Begins an episode for `policy`: its begin_episode() hook, then reset or resume.
template <Environment Env, class P>
typename Env::Observation start_episode(Env& env, P& policy, Rng& rng, EpisodeStart start) {
  begin_episode(policy);
  return start == EpisodeStart::resume ? resume(env, rng) : env.reset(rng);
}

template <Environment Env, class P, class OnStep = Ignore, class OnEnd = Ignore>
  requires PolicyFor<P, Env> && std::invocable<OnStep&, const RolloutStep<Env>&> &&
           std::invocable<OnEnd&, const Env&, const RolloutResult&>
RolloutResult rollout(Env& env, P& policy, Rng& rng, const RolloutOptions& opt = {}, OnStep&& on_step = {},
                      OnEnd&& on_end = {}) {
  typename Env::Observation obs = start_episode(env, policy, rng, opt.start);
  on_step(RolloutStep<Env>{0, obs, Scalar(0), false});
  RolloutResult r;
  while (r.steps < Env::horizon) {
    const auto s = env.step(policy.act(obs, rng, opt.deterministic));
    ++r.steps;
    r.ret += s.reward;
    r.terminal = s.terminal;
    obs = s.observation;
    on_step(RolloutStep<Env>{r.steps, obs, s.reward, s.terminal});
    if (s.terminal) break;
  }
  on_end(std::as_const(env), std::as_const(r));
  return r;
}

}  // namespace lirf
