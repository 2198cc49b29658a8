#pragma once
// History<Env, H>: the paper's history-based POMDP policies see the last H observations.
// The wrapper is itself an Environment (and Actionable / Interactive when Env is), so any
// algorithm takes it in place of the raw world. Newest observation first; at reset the first
// observation fills all H slots.
#include <concepts>
#include <type_traits>
#include <utility>

#include "lirf/core/concepts.hpp"
#include "lirf/core/extension.hpp"

namespace lirf {

template <Environment Env, int H>
  requires(H >= 1)
class History {
 public:
  using Base = Env;
  static constexpr int frame_dim = dim_v<typename Env::Observation>;
  using Observation = Vec<H * frame_dim>;
  using Action = typename Env::Action;
  static constexpr int horizon = Env::horizon;
  static constexpr int length = H;

  template <class... Args>
    requires std::constructible_from<Env, Args...>
  explicit History(Args&&... args) : env_(std::forward<Args>(args)...) {}

  Observation reset(Rng& rng) { return fill(env_.reset(rng)); }

  Step<Observation> step(const Action& a) {
    Step<typename Env::Observation> s = env_.step(a);
    // Shift older frames back by one slot; the newest goes first.
    for (int k = H - 1; k > 0; --k)
      stack_.template segment<frame_dim>(k * frame_dim) =
          stack_.template segment<frame_dim>((k - 1) * frame_dim);
    stack_.template head<frame_dim>() = s.observation;
    return {stack_, s.reward, s.terminal};
  }

  Observation observe() const { return stack_; }

  // Restarts the history from the world as it is now (lirf::resume), without resetting it: after
  // the world was moved through another view (a probe), the stacked frames would be stale.
  Observation resume(Rng& rng) { return fill(lirf::resume(env_, rng)); }

  const Env& base() const { return env_; }
  Env& base() { return env_; }

  // Actionable: a state is the world's; restoring starts a fresh history from it.
  using State = WrappedState<Env>;

  auto state() const requires ActionableEnvironment<Env> { return env_.state(); }
  Observation restore(const State& s) requires ActionableEnvironment<Env> {
    return fill(env_.restore(s));
  }
  bool success() const requires ActionableEnvironment<Env> { return env_.success(); }
  State sample_success(Rng& rng) requires ActionableEnvironment<Env> {
    return env_.sample_success(rng);
  }
  // The probe sees histories too.
  auto probe() requires InteractiveEnvironment<Env> {
    return History<ProbeOf<Env>, H>(env_.probe());
  }

 private:
  Observation fill(const typename Env::Observation& o) {
    for (int k = 0; k < H; ++k) stack_.template segment<frame_dim>(k * frame_dim) = o;
    return stack_;
  }

  Env env_;
  Observation stack_ = Observation::Zero();
};

// A policy written for single frames, driving a History<..., H> view: it sees the newest frame
// (e.g. a world's scripted probe acting in the probe view of History<World, H>).
template <class P, int H>
  requires(H >= 1)
struct OnNewestFrame {
  static constexpr int frame_dim = dim_v<typename P::Observation>;
  using Observation = Vec<H * frame_dim>;
  using Action = typename P::Action;
  P policy;

  Action act(const Observation& o, Rng& rng, bool deterministic) {
    return policy.act(o.template head<frame_dim>(), rng, deterministic);
  }
  void begin_episode() { lirf::begin_episode(policy); }
};

}  // namespace lirf
