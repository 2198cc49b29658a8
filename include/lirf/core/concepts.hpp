#pragma once
// The contracts every piece of lirf is written against. A type that does not conform fails
// with the concept's name in the compiler's message (see tests/test_concepts.cpp).
#include <concepts>
#include <type_traits>
#include <utility>

#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

// A fixed-size column vector of lirf::Scalar: observations and actions.
template <class V>
concept FixedVector = requires {
  typename V::Scalar;
  requires std::same_as<typename V::Scalar, Scalar>;
  requires V::RowsAtCompileTime > 0;
  requires V::ColsAtCompileTime == 1;
};

// An episodic world. Actions live in [-1, 1]^n; the horizon is fixed and enforced by the
// training loop (truncation, which bootstraps), `terminal` ends an episode for good.
// observe() returns what the agent would see now, without changing the world.
template <class E>
concept Environment = requires(E& e, const E& ce, const typename E::Action& a, Rng& rng) {
  requires FixedVector<typename E::Observation>;
  requires FixedVector<typename E::Action>;
  { E::horizon } -> std::convertible_to<int>;
  requires E::horizon > 0;
  { e.reset(rng) } -> std::same_as<typename E::Observation>;
  { e.step(a) } -> std::same_as<Step<typename E::Observation>>;
  { ce.observe() } -> std::same_as<typename E::Observation>;
};

// A world whose whole physical instance can be captured and brought back: an actionable
// example. success() is ground truth, for evaluation and the GT-state baseline only;
// sample_success() stands for the user handing the robot a real successful instance.
template <class E>
concept ActionableEnvironment =
    Environment<E> &&
    requires(E& e, const E& ce, Rng& rng, const typename E::State& s) {
      typename E::State;
      { ce.state() } -> std::same_as<typename E::State>;
      { e.restore(s) } -> std::same_as<typename E::Observation>;
      { ce.success() } -> std::same_as<bool>;
      { e.sample_success(rng) } -> std::same_as<typename E::State>;
    };

// The IRF POMDP: the same world seen through a probe with its own actions and horizon.
// probe() returns a view onto this world; the view's reset() moves only the robot.
template <class E>
concept InteractiveEnvironment = ActionableEnvironment<E> && requires(E& e) {
  { e.probe() } -> Environment;
};

template <class E> using ProbeOf = std::remove_cvref_t<decltype(std::declval<E&>().probe())>;

// What a wrapper (History, TimeFeature) calls its State: the wrapped world's, or an empty tag
// when the world is not actionable (its state() and restore() are then not available).
struct NoState {};
template <class E> struct wrapped_state { using type = NoState; };
template <ActionableEnvironment E> struct wrapped_state<E> { using type = typename E::State; };
template <class E> using WrappedState = typename wrapped_state<E>::type;

// Something that maps an observation to an action. `deterministic` asks for the mode.
// A policy names its Observation and Action types: Eigen's converting constructors would
// otherwise let a policy for another observation size look callable.
template <class P, class O, class A>
concept Policy = requires(P& p, const O& o, Rng& rng) {
  requires std::same_as<typename P::Observation, O>;
  requires std::same_as<typename P::Action, A>;
  { p.act(o, rng, bool{}) } -> std::same_as<A>;
};

template <class P, class E>
concept PolicyFor = Environment<E> && Policy<P, typename E::Observation, typename E::Action>;

// A success classifier D(o) = sigmoid(logit(o)) on single observations. Like a policy, it names
// the Observation it judges, for the same reason: a classifier of another frame size would
// otherwise look callable and fail only deep inside the code that uses it.
template <class C, class O>
concept Classifier = requires(const C& c, const O& o) {
  requires std::same_as<typename C::Observation, O>;
  { c.logit(o) } -> std::convertible_to<Scalar>;
  { c.probability(o) } -> std::convertible_to<Scalar>;
};

// The single observation ("frame") a classifier judges: wrappers such as History expose the
// wrapped world through base(); a world may offer frame() (e.g. the scene without the robot's
// own pose); otherwise it is observe().
template <class E>
auto frame(const E& e) {
  if constexpr (requires { e.base(); }) return frame(e.base());
  else if constexpr (requires { { e.frame() } -> FixedVector; }) return e.frame();
  else return e.observe();
}
template <class E> using FrameOf = std::remove_cvref_t<decltype(frame(std::declval<const E&>()))>;

// A new task episode from the world as it is now, without reset: LIRF+Verify's re-perform after
// the probe had the world. A world may offer resume(rng) for what the hand-over means to it (the
// bundled door brings the task robot back to its start pose; the door and latch stay as they
// are); wrappers such as History and TimeFeature restart their history and clock through it.
// Otherwise the task episode starts from observe().
template <class E>
auto resume(E& e, Rng& rng) {
  if constexpr (requires { e.resume(rng); }) return e.resume(rng);
  else return e.observe();
}

}  // namespace lirf
