#pragma once
// AngleOdometry<Env, SinIndex, Fold, OnResume>: the observation gains one entry, how far an
// aliased angle that Env shows has turned since the episode began, in half turns (radians / pi).
//
// Env's observation holds (sin k theta, cos k theta) at SinIndex and SinIndex + 1, with k = Fold:
// a part that looks the same every 1/k of a turn (the door's four-arm knob, the valve's four
// prongs: k = 4), so one frame gives theta only modulo 2 pi / k. Between two consecutive frames,
// though, k theta moves by less than half a turn whenever the part turns by less than pi / k a
// step (the door's knob at most 34 degrees, under 45; docs/worlds.md), and the step can then be
// read without ambiguity as the shortest way from one reading to the next. Summed from the
// episode's first frame, those steps give theta(t) - theta(0) exactly, however many aliasing
// periods the part has passed: the amount of turning a task policy with memory knows it has done.
// A recurrent encoder could learn this sum; History<Env, H> cannot hold it past H frames.
//
// Why: on the door a latch a quarter turn short and a locked one give the same frame, and a
// task policy that sees two frames cannot tell whether it has turned the knob by a quarter or by
// a half (docs/results/door_locking.md). On the valve, a half turn has to be completed through
// identical-looking quarter turns. The entry is computed from the observations alone, never from
// the world's state, so it carries no ground truth: it is a function of what the policy has seen.
//
// reset() and restore() begin a new count at 0 from the angle as it is then. resume() (Verify's
// re-perform, after the probe had the world) does either, as OnResume says:
//  - restart: a new count at 0, as if the re-perform were a new episode. A task policy that
//    stopped where it believed the part was done then turns it as far again.
//  - carry: the count goes on from where the task policy left it, plus the turning between its
//    last frame and the resumed one, read the short way round like any step; the task policy
//    remembers how far it has turned. That reading is exact while the probe and the return to
//    the start pose turn the part by less than pi / k in all; the probe view does not pass
//    through this wrapper, so its own steps are not summed.
// The probe view is Env's own, and frame()
// reaches Env through base(), so neither the probe nor the classifier sees the count. The count
// is not part of the world's State: restore(s) followed by the same actions gives the same
// observations. If the part turns by pi / k or more in one step the reading is wrong, by a whole
// 2 pi / k; a world must bound its angular speed for this wrapper to be used on it.
#include <cmath>
#include <concepts>
#include <numbers>
#include <utility>

#include "lirf/core/concepts.hpp"

namespace lirf {

enum class OdometryOnResume { restart, carry };

template <Environment Env, int SinIndex, int Fold, OdometryOnResume OnResume = OdometryOnResume::restart>
  requires(SinIndex >= 0 && SinIndex + 1 < dim_v<typename Env::Observation> && Fold >= 1)
class AngleOdometry {
 public:
  using Base = Env;
  static constexpr int base_dim = dim_v<typename Env::Observation>;
  using Observation = Vec<base_dim + 1>;
  using Action = typename Env::Action;
  static constexpr int horizon = Env::horizon;
  static constexpr int sin_index = SinIndex;
  static constexpr int fold = Fold;
  static constexpr OdometryOnResume on_resume = OnResume;

  template <class... Args>
    requires std::constructible_from<Env, Args...>
  explicit AngleOdometry(Args&&... args) : env_(std::forward<Args>(args)...) {}

  Observation reset(Rng& rng) { return start(env_.reset(rng)); }

  Step<Observation> step(const Action& a) {
    const Step<typename Env::Observation> s = env_.step(a);
    advance(s.observation);
    return {with_count(s.observation), s.reward, s.terminal};
  }

  Observation observe() const { return with_count(env_.observe()); }
  double turned() const { return turned_; }  // radians since the count began

  // A re-perform from the world as it is (lirf::resume): the count begins again or goes on.
  Observation resume(Rng& rng) {
    const typename Env::Observation o = lirf::resume(env_, rng);
    if constexpr (OnResume == OdometryOnResume::restart) return start(o);
    else {
      advance(o);
      return with_count(o);
    }
  }

  const Env& base() const { return env_; }
  Env& base() { return env_; }

  using State = WrappedState<Env>;

  auto state() const requires ActionableEnvironment<Env> { return env_.state(); }
  Observation restore(const State& s) requires ActionableEnvironment<Env> { return start(env_.restore(s)); }
  bool success() const requires ActionableEnvironment<Env> { return env_.success(); }
  State sample_success(Rng& rng) requires ActionableEnvironment<Env> { return env_.sample_success(rng); }
  auto probe() requires InteractiveEnvironment<Env> { return env_.probe(); }

 private:
  static double phase_of(const typename Env::Observation& o) {
    return std::atan2(static_cast<double>(o[SinIndex]), static_cast<double>(o[SinIndex + 1]));
  }
  void advance(const typename Env::Observation& o) {
    const double phase = phase_of(o);
    double d = phase - phase_;  // the shortest way from the last reading: into [-pi, pi)
    d -= 2 * std::numbers::pi * std::floor((d + std::numbers::pi) / (2 * std::numbers::pi));
    turned_ += d / Fold;
    phase_ = phase;
  }
  Observation start(const typename Env::Observation& o) {
    turned_ = 0;
    phase_ = phase_of(o);
    return with_count(o);
  }
  Observation with_count(const typename Env::Observation& o) const {
    Observation out;
    out.template head<base_dim>() = o;
    out[base_dim] = static_cast<Scalar>(turned_ / std::numbers::pi);
    return out;
  }

  Env env_;
  double turned_ = 0;  // radians
  double phase_ = 0;   // k theta of the last frame, in (-pi, pi]
};

}  // namespace lirf
