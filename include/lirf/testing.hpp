#pragma once
// Helpers for unit tests of code built on lirf (ours and downstream): a tiny aliased world that
// is an InteractiveEnvironment (MiniDoor), a wrapper that proves learning code never reads
// ground truth (SuccessGuard), lambda policies, and success-rate checks. No Bullet.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <type_traits>
#include <utility>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/rl/evaluate.hpp"

namespace lirf::testing {

inline constexpr double deg = std::numbers::pi / 180.0;

// Angle in (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// MiniDoor: the door-locking task in two numbers. A slider at p in [0, 1] (0 = closed) and a
// latch at angle theta. The door is locked when closed (p < 0.05) with the latch within +-40
// degrees; success is being locked. The latch has four identical handles, so the observation
// shows it only modulo 90 degrees: (p, sin 4 theta, cos 4 theta). The user's examples are locked
// doors with the latch within 10 degrees of centre; episodes start open with the latch at
// 90 +- 10 degrees, which looks exactly like them: closing the door looks like success to any
// single-frame classifier, yet the latch must still turn by -90 (three full turns).
//
// Task actions (push, turn) in [-1, 1]: p -= 0.25 min(1, 2 push) (full force from push 0.5),
// theta += 30 deg * turn (latch first); a locked slider does not open. The probe (the IRF's
// view) only pulls, for 3 steps: p += 0.3 min(1, 2 pull) unless locked, so an unlocked door
// opens visibly and a locked one stays shut; as in the paper's door, the probe cannot turn the
// latch, except that yanking a locked door (pull > 0.9) rattles the latch 15 degrees loose, so
// a careless IRF destroys positive examples. Full force at half the action range keeps SAC's
// optimum away from tanh saturation, where its entropy collapses and the temperature explodes.
class MiniDoor {
 public:
  using State = Eigen::Vector2d;  // (p, theta in radians)
  using Observation = Vec<3>;
  using Action = Vec<2>;
  static constexpr int horizon = 8;
  static constexpr double push_rate = 0.25, turn_rate = 30 * deg;
  static constexpr double pull_rate = 0.3, jolt_above = 0.9, jolt = 15 * deg;
  static constexpr double closed_below = 0.05, lock_half_width = 40 * deg;

  Observation reset(Rng& rng) {
    s_ = State(rng.uniform(0.5, 1.0), rng.uniform(80 * deg, 100 * deg));
    return observe();
  }

  Step<Observation> step(const Action& a) {
    move(clip(a[1]) * turn_rate, -clip(2 * a[0]) * push_rate, "MiniDoor::step");
    return {observe(), 0, false};
  }

  Observation observe() const {
    return Observation(static_cast<Scalar>(s_[0]), static_cast<Scalar>(std::sin(4 * s_[1])),
                       static_cast<Scalar>(std::cos(4 * s_[1])));
  }

  bool locked() const { return s_[0] < closed_below && std::abs(wrap_angle(s_[1])) < lock_half_width; }

  // ActionableEnvironment.
  State state() const { return s_; }
  Observation restore(const State& s) {
    require(s.allFinite() && s[0] >= 0 && s[0] <= 1, "MiniDoor::restore", "state must be finite with p in [0, 1]",
            s.transpose());
    s_ = State(s[0], wrap_angle(s[1]));
    return observe();
  }
  bool success() const { return locked(); }  // ground truth
  // A locked door handed over by the user: shut, latch near centre.
  State sample_success(Rng& rng) {
    return State(0.0, rng.uniform(-10 * deg, 10 * deg));
  }

  // The IRF's view of the same world.
  // It feels only the slider (its gripper holds the fixed handle, as in the paper's door).
  class Probe {
   public:
    using Observation = Vec<1>;
    using Action = Vec<1>;
    static constexpr int horizon = 3;
    explicit Probe(MiniDoor* world) : w_(world) {}
    Observation reset(Rng&) { return observe(); }  // no robot to move: the door is untouched
    Step<Observation> step(const Action& a) {
      require(std::isfinite(a[0]), "MiniDoor::Probe::step", "action must be finite", a[0]);
      // A yank on a locked door rattles the latch loose, away from centre: examples can be
      // destroyed (never repaired: the probe cannot lock a door).
      if (w_->locked() && a[0] > jolt_above) {
        const double t = w_->s_[1];
        w_->s_[1] = wrap_angle(t + (t >= 0 ? jolt : -jolt));
      }
      w_->move(0.0, clip(2 * a[0]) * pull_rate, "MiniDoor::Probe::step");
      return {observe(), 0, false};
    }
    Observation observe() const { return Observation(static_cast<Scalar>(w_->s_[0])); }

   private:
    MiniDoor* w_;
  };
  Probe probe() { return Probe(this); }

  // A privileged scripted controller (it reads theta): the expert for GAIfO demonstrations.
  Action expert_action() const {
    return Action(1.0f, static_cast<Scalar>(std::clamp(-wrap_angle(s_[1]) / turn_rate, -1.0, 1.0)));
  }

 private:
  static double clip(Scalar v) {
    return std::clamp(static_cast<double>(v), -1.0, 1.0);
  }
  // Latch first, then the slider; a locked slider does not open.
  void move(double dtheta, double dp, const char* where) {
    require(std::isfinite(dtheta) && std::isfinite(dp), where, "action must be finite", dtheta);
    s_[1] = wrap_angle(s_[1] + dtheta);
    const double p = std::clamp(s_[0] + dp, 0.0, 1.0);
    if (!(locked() && p > s_[0])) s_[0] = p;
  }

  State s_ = State(1.0, 90 * deg);
};

static_assert(InteractiveEnvironment<MiniDoor>);

// Wraps a world so that success() throws lirf::Error while armed, and counts every call: arm it
// around learning code to prove the code never reads ground truth. Everything else forwards,
// and base() lets frame() see through it.
template <ActionableEnvironment W>
class SuccessGuard {
 public:
  using Base = W;
  using Observation = typename W::Observation;
  using Action = typename W::Action;
  using State = typename W::State;
  static constexpr int horizon = W::horizon;

  template <class... Args>
    requires std::constructible_from<W, Args...>
  explicit SuccessGuard(Args&&... args) : w_(std::forward<Args>(args)...) {}

  Observation reset(Rng& rng) { return w_.reset(rng); }
  Step<Observation> step(const Action& a) { return w_.step(a); }
  Observation observe() const { return w_.observe(); }
  // Only where the world has its own: lirf::resume falls back to observe() otherwise, and would
  // do so for the guard too if it always offered resume().
  Observation resume(Rng& rng)
    requires requires(W& w, Rng& r) { w.resume(r); }
  {
    return w_.resume(rng);
  }
  State state() const { return w_.state(); }
  Observation restore(const State& s) { return w_.restore(s); }
  State sample_success(Rng& rng) { return w_.sample_success(rng); }
  bool success() const {
    ++calls_;
    if (armed_) throw Error("SuccessGuard::success", "ground truth read while the guard is armed", to_text(calls_));
    return w_.success();
  }
  auto probe()
    requires InteractiveEnvironment<W>
  {
    return w_.probe();
  }

  void arm() { armed_ = true; }
  void disarm() { armed_ = false; }
  bool armed() const { return armed_; }
  long calls() const { return calls_; }
  const W& base() const { return w_; }
  W& base() { return w_; }

 private:
  W w_;
  bool armed_ = false;
  mutable long calls_ = 0;
};

// Arms a guard for a scope.
template <class G>
class ArmedScope {
 public:
  explicit ArmedScope(G& g) : g_(g) { g_.arm(); }
  ~ArmedScope() { g_.disarm(); }
  ArmedScope(const ArmedScope&) = delete;
  ArmedScope& operator=(const ArmedScope&) = delete;

 private:
  G& g_;
};

// A Policy from a callable f(observation, rng) -> action (scripted controllers, manual IRFs).
template <class O, class A, class F>
class ScriptedPolicy {
 public:
  using Observation = O;
  using Action = A;
  explicit ScriptedPolicy(F f) : f_(std::move(f)) {}
  Action act(const Observation& o, Rng& rng, bool) { return f_(o, rng); }

 private:
  F f_;
};
template <class O, class A, class F>
ScriptedPolicy<O, A, std::decay_t<F>> scripted(F&& f) {
  return ScriptedPolicy<O, A, std::decay_t<F>>(std::forward<F>(f));
}

// A constant action in any observation space (e.g. "pull, don't twist" on MiniDoor's probe).
template <class O, class A>
struct ConstantPolicy {
  using Observation = O;
  using Action = A;
  A action = A::Zero();
  Action act(const Observation&, Rng&, bool) { return action; }
};

// Ground-truth success rate of a policy, for test assertions and reports.
struct SuccessCheck {
  double rate = 0;
  double required = 0;
  int episodes = 0;
  bool passed = false;
  std::string message;  // "success rate 0.93 over 100 episodes (required >= 0.90)"
};

template <ActionableEnvironment Env, class P>
  requires PolicyFor<P, Env>
double success_rate(Env& env, P& policy, int episodes, Rng& rng, bool deterministic = true) {
  return evaluate(env, policy, episodes, rng, deterministic).success_rate;
}

template <ActionableEnvironment Env, class P>
  requires PolicyFor<P, Env>
SuccessCheck check_success_rate(Env& env, P& policy, int episodes, double required, Rng& rng,
                                bool deterministic = true) {
  SuccessCheck c;
  c.rate = success_rate(env, policy, episodes, rng, deterministic);
  c.required = required;
  c.episodes = episodes;
  c.passed = c.rate >= required;
  c.message = "success rate " + to_text(c.rate) + " over " + std::to_string(episodes) + " episodes (required >= " +
              to_text(required) + ")";
  return c;
}

}  // namespace lirf::testing
