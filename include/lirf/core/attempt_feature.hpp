#pragma once
// AttemptFeature<Env, Cap>: the observation gains one entry, how many times in a row the episode
// was begun again from the world as it is: min(a, Cap) / Cap, where a is the number of resume()
// calls since the last reset() that followed a step() of the task policy. A fresh start reads 0;
// the first re-perform 1/Cap. A resume() with no task step since the last reset() or resume()
// begins no new attempt: Verify (reward/verify.hpp) starts every perform with resume(), its
// first one too, right after the caller's reset(), and that first perform is a first try.
//
// Why: LIRF+Verify (Alg. 2) re-performs the task policy from the world as the probe left it
// whenever the verdict is "not yet". A memoryless pi_T on a world whose failure looks like a
// fresh start (on the bundled door: the latch a quarter turn short looks locked, and after the
// probe pulls the door open the hand is back at its start pose) sees the same picture as at the
// start and does the same again. With this entry it can tell a re-perform from a first try and
// learn a different act for it, if it is trained on re-performs (TaskRewardConfig::retries).
// The entry is the hand-over's own count: resume() is only called after a verdict of "no
// success" (by Verify, or by Verify-aware training), so no ground truth reaches the policy.
//
// The probe view is Env's own: the probe does not see the count. frame() reaches Env through
// base(), so the classifier does not see it either.
#include <algorithm>
#include <concepts>
#include <utility>

#include "lirf/core/concepts.hpp"

namespace lirf {

template <Environment Env, int Cap = 3>
  requires(Cap >= 1)
class AttemptFeature {
 public:
  using Base = Env;
  static constexpr int base_dim = dim_v<typename Env::Observation>;
  using Observation = Vec<base_dim + 1>;
  using Action = typename Env::Action;
  static constexpr int horizon = Env::horizon;
  static constexpr int cap = Cap;

  template <class... Args>
    requires std::constructible_from<Env, Args...>
  explicit AttemptFeature(Args&&... args) : env_(std::forward<Args>(args)...) {}

  Observation reset(Rng& rng) {
    attempt_ = 0;
    acted_ = false;
    return with_attempt(env_.reset(rng));
  }

  Step<Observation> step(const Action& a) {
    const Step<typename Env::Observation> s = env_.step(a);
    acted_ = true;
    return {with_attempt(s.observation), s.reward, s.terminal};
  }

  Observation observe() const { return with_attempt(env_.observe()); }

  // Another attempt from the world as it is (lirf::resume): the count goes up if the task
  // policy has acted since the last reset() or resume().
  Observation resume(Rng& rng) {
    const auto o = lirf::resume(env_, rng);
    if (acted_) attempt_ = std::min(attempt_ + 1, Cap);
    acted_ = false;
    return with_attempt(o);
  }
  int attempt() const { return attempt_; }  // 0 on a fresh start, at most Cap

  const Env& base() const { return env_; }
  Env& base() { return env_; }

  using State = WrappedState<Env>;

  auto state() const requires ActionableEnvironment<Env> { return env_.state(); }
  // restore() moves the world (for a probe episode, or to put it back after one) and leaves the
  // count alone: only reset() begins a first try. The count is not part of the world's state.
  Observation restore(const State& s) requires ActionableEnvironment<Env> { return with_attempt(env_.restore(s)); }
  bool success() const requires ActionableEnvironment<Env> { return env_.success(); }
  State sample_success(Rng& rng) requires ActionableEnvironment<Env> { return env_.sample_success(rng); }
  auto probe() requires InteractiveEnvironment<Env> { return env_.probe(); }

 private:
  Observation with_attempt(const typename Env::Observation& o) const {
    Observation out;
    out.template head<base_dim>() = o;
    out[base_dim] = static_cast<Scalar>(attempt_) / static_cast<Scalar>(Cap);
    return out;
  }

  Env env_;
  int attempt_ = 0;
  bool acted_ = false;  // a task step since the last reset() or resume()
};

}  // namespace lirf
