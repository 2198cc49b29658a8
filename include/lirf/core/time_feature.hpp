#pragma once
// TimeFeature<Env>: the observation gains one entry, the fraction of the episode left,
// 1 - t / horizon (1 after reset, 0 after the last step), and the last step is terminal.
//
// Why: a fixed-horizon task whose reward comes at t = T (Eq. 2's lambda D(o*)) is not Markov in
// an observation without time. The critic sees the same state paid ~0 before T and lambda D(o*)
// at T, and has to average the two; truncating at T and bootstrapping past it only adds a guess
// about a future that never comes. With the time left observed, the terminal reward is a
// deterministic function of what the agent sees, and ending the episode at T is then correct
// rather than a truncation (Pardo et al., "Time Limits in Reinforcement Learning", 2018).
//
// The wrapper forwards everything else (state, restore, success, the probe, frame) to Env, so it
// composes with History: TimeFeature<History<DoorLock, 2>>. restore() and resume() restart the
// clock: they start a new episode from the world as it is.
//
// The probe: ProbeClock::own gives it a clock of its own (TimeFeature of Env's probe view);
// ProbeClock::none leaves Env's probe view as it is. Eq. 1 pays the probe at every step, so its
// reward is Markov without time, and a probe trained on Env (without the wrapper) can then be used
// with a time-aware task policy.
#include <concepts>
#include <type_traits>
#include <utility>

#include "lirf/core/concepts.hpp"

namespace lirf {

enum class ProbeClock { own, none };

template <Environment Env, ProbeClock Clock = ProbeClock::own>
class TimeFeature {
 public:
  using Base = Env;
  static constexpr int base_dim = dim_v<typename Env::Observation>;
  using Observation = Vec<base_dim + 1>;
  using Action = typename Env::Action;
  static constexpr int horizon = Env::horizon;

  template <class... Args>
    requires std::constructible_from<Env, Args...>
  explicit TimeFeature(Args&&... args) : env_(std::forward<Args>(args)...) {}

  Observation reset(Rng& rng) { return start(env_.reset(rng)); }

  Step<Observation> step(const Action& a) {
    const Step<typename Env::Observation> s = env_.step(a);
    t_ = t_ < horizon ? t_ + 1 : horizon;
    return {with_time(s.observation), s.reward, s.terminal || t_ >= horizon};
  }

  Observation observe() const { return with_time(env_.observe()); }
  int elapsed() const { return t_; }  // steps since the clock last started

  // A new episode from the world as it is now (after a probe moved it; lirf::resume): the clock
  // restarts.
  Observation resume(Rng& rng) { return start(lirf::resume(env_, rng)); }

  const Env& base() const { return env_; }
  Env& base() { return env_; }

  using State = WrappedState<Env>;

  auto state() const requires ActionableEnvironment<Env> { return env_.state(); }
  Observation restore(const State& s) requires ActionableEnvironment<Env> { return start(env_.restore(s)); }
  bool success() const requires ActionableEnvironment<Env> { return env_.success(); }
  State sample_success(Rng& rng) requires ActionableEnvironment<Env> { return env_.sample_success(rng); }
  auto probe() requires InteractiveEnvironment<Env> {
    if constexpr (Clock == ProbeClock::own) return TimeFeature<ProbeOf<Env>>(env_.probe());
    else return env_.probe();
  }

 private:
  Observation start(const typename Env::Observation& o) {
    t_ = 0;
    return with_time(o);
  }
  Observation with_time(const typename Env::Observation& o) const {
    Observation out;
    out.template head<base_dim>() = o;
    out[base_dim] = Scalar(1) - static_cast<Scalar>(t_) / static_cast<Scalar>(horizon);
    return out;
  }

  Env env_;
  int t_ = 0;
};

}  // namespace lirf
