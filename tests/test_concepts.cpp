#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "lirf/core/angle_odometry.hpp"
#include "lirf/core/attempt_feature.hpp"
#include "lirf/core/concepts.hpp"
#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/envs/pendulum.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/reward/classifier.hpp"

namespace {

// A minimal world with a hidden bit, for the actionable / interactive contracts.
struct Coin {
  using Observation = lirf::Vec<2>;
  using Action = lirf::Vec<1>;
  using State = lirf::Vec<3>;
  static constexpr int horizon = 5;
  State s = State::Zero();
  Observation reset(lirf::Rng& rng) { s << 0, 0, rng.bernoulli(0.5) ? 1 : 0; return observe(); }
  lirf::Step<Observation> step(const Action& a) { s[0] += a[0]; s[1] += 1; return {observe(), 0, false}; }
  Observation observe() const { return Observation(s[0], s[1]); }
  State state() const { return s; }
  Observation restore(const State& x) { s = x; return observe(); }
  bool success() const { return s[2] > 0.5f; }
  State sample_success(lirf::Rng&) { return State(0, 0, 1); }
  struct Probe {
    Coin* world;
    using Observation = lirf::Vec<1>;
    using Action = lirf::Vec<1>;
    static constexpr int horizon = 2;
    Observation reset(lirf::Rng&) { return observe(); }
    lirf::Step<Observation> step(const Action&) { return {observe(), 0, false}; }
    Observation observe() const { return Observation(world->s[2] > 0.5f && world->s[0] > 0 ? 1.f : 0.f); }
  };
  Probe probe() { return Probe{this}; }
};

struct NoHorizon {
  using Observation = lirf::Vec<2>;
  using Action = lirf::Vec<1>;
  Observation reset(lirf::Rng&);
  lirf::Step<Observation> step(const Action&);
  Observation observe() const;
};
struct DynamicObs {
  using Observation = Eigen::VectorXf;
  using Action = lirf::Vec<1>;
  static constexpr int horizon = 3;
  Observation reset(lirf::Rng&);
  lirf::Step<Observation> step(const Action&);
  Observation observe() const;
};
struct DoubleAction {
  using Observation = lirf::Vec<2>;
  using Action = Eigen::Vector2d;
  static constexpr int horizon = 3;
  Observation reset(lirf::Rng&);
  lirf::Step<Observation> step(const Action&);
  Observation observe() const;
};
struct ConstantPolicy {
  using Observation = lirf::Vec<3>;
  using Action = lirf::Vec<1>;
  lirf::Vec<1> act(const lirf::Vec<3>&, lirf::Rng&, bool) { return lirf::Vec<1>::Zero(); }
};
struct Threshold {
  using Observation = lirf::Vec<2>;
  float logit(const lirf::Vec<2>& o) const { return o[0]; }
  float probability(const lirf::Vec<2>& o) const { return 1.f / (1.f + std::exp(-o[0])); }
};
// Eigen converts between sizes and scalar types implicitly, so each of these would be callable
// on a Vec<2> if the concepts did not compare the named Observation / Action types.
struct WideThreshold {
  using Observation = lirf::Vec<3>;
  float logit(const Observation& o) const { return o[0]; }
  float probability(const Observation& o) const { return 1.f / (1.f + std::exp(-o[0])); }
};
struct DoubleThreshold {
  using Observation = Eigen::Vector2d;
  double logit(const Observation& o) const { return o[0]; }
  double probability(const Observation& o) const { return 1 / (1 + std::exp(-o[0])); }
};
struct UnnamedThreshold {
  float logit(const lirf::Vec<2>& o) const { return o[0]; }
  float probability(const lirf::Vec<2>& o) const { return 1.f / (1.f + std::exp(-o[0])); }
};
struct WideActionPolicy {
  using Observation = lirf::Vec<3>;
  using Action = lirf::Vec<2>;
  Action act(const Observation&, lirf::Rng&, bool) { return Action::Zero(); }
};

}  // namespace

static_assert(lirf::Environment<lirf::Pendulum>);
static_assert(!lirf::ActionableEnvironment<lirf::Pendulum>);
static_assert(lirf::InteractiveEnvironment<Coin>);
static_assert(!lirf::Environment<NoHorizon>);
static_assert(!lirf::Environment<DynamicObs>);
static_assert(!lirf::Environment<DoubleAction>);
static_assert(!lirf::Environment<int>);
static_assert(lirf::PolicyFor<ConstantPolicy, lirf::Pendulum>);
static_assert(!lirf::PolicyFor<ConstantPolicy, Coin>);
static_assert(lirf::Classifier<Threshold, lirf::Vec<2>>);
static_assert(!lirf::Classifier<ConstantPolicy, lirf::Vec<2>>);
static_assert(!lirf::Classifier<WideThreshold, lirf::Vec<2>>);
static_assert(!lirf::Classifier<DoubleThreshold, lirf::Vec<2>>);
static_assert(!lirf::Classifier<UnnamedThreshold, lirf::Vec<2>>);
static_assert(!lirf::PolicyFor<WideActionPolicy, lirf::Pendulum>);
// The bundled classifier names what it judges.
static_assert(lirf::Classifier<lirf::SuccessClassifier<lirf::Mlp<3, 8, 1>>, lirf::Vec<3>>);
static_assert(!lirf::Classifier<lirf::SuccessClassifier<lirf::Mlp<3, 8, 1>>, lirf::Vec<4>>);
// The history wrapper keeps every contract its world satisfies.
static_assert(lirf::Environment<lirf::History<lirf::Pendulum, 4>>);
static_assert(!lirf::ActionableEnvironment<lirf::History<lirf::Pendulum, 4>>);
static_assert(lirf::InteractiveEnvironment<lirf::History<Coin, 3>>);
static_assert(std::same_as<lirf::History<Coin, 3>::Observation, lirf::Vec<6>>);
static_assert(std::same_as<lirf::FrameOf<lirf::History<Coin, 3>>, lirf::Vec<2>>);
static_assert(lirf::InteractiveEnvironment<lirf::TimeFeature<lirf::History<Coin, 3>>>);
static_assert(!lirf::ActionableEnvironment<lirf::TimeFeature<lirf::Pendulum>>);
static_assert(std::same_as<lirf::TimeFeature<lirf::History<Coin, 3>>::Observation, lirf::Vec<7>>);
static_assert(std::same_as<lirf::FrameOf<lirf::TimeFeature<lirf::History<Coin, 3>>>, lirf::Vec<2>>);
// ProbeClock::none: the task view gains the clock, the probe view is the wrapped world's own.
static_assert(std::same_as<lirf::ProbeOf<lirf::TimeFeature<lirf::History<Coin, 3>, lirf::ProbeClock::none>>,
                           lirf::ProbeOf<lirf::History<Coin, 3>>>);
static_assert(std::same_as<lirf::TimeFeature<lirf::History<Coin, 3>, lirf::ProbeClock::none>::Observation, lirf::Vec<7>>);

TEST_CASE("History stacks the last H observations newest first and refills on reset and restore") {
  lirf::Rng rng(1);
  lirf::History<Coin, 3> env;
  auto o = env.reset(rng);
  CHECK(o == lirf::Vec<6>(0, 0, 0, 0, 0, 0));
  env.step(lirf::Vec<1>(2));
  o = env.step(lirf::Vec<1>(3)).observation;
  CHECK(o == lirf::Vec<6>(5, 2, 2, 1, 0, 0));
  o = env.step(lirf::Vec<1>(1)).observation;
  CHECK(o == lirf::Vec<6>(6, 3, 5, 2, 2, 1));
  CHECK(env.observe() == o);
  CHECK(lirf::frame(env) == lirf::Vec<2>(6, 3));
  o = env.restore(Coin::State(1, 1, 1));
  CHECK(o == lirf::Vec<6>(1, 1, 1, 1, 1, 1));
  CHECK(env.success());
  env.step(lirf::Vec<1>(2));
  CHECK(env.resume(rng) == lirf::Vec<6>(3, 2, 3, 2, 3, 2));
  auto probe = env.probe();
  static_assert(std::same_as<decltype(probe)::Observation, lirf::Vec<3>>);
  CHECK(probe.reset(rng) == lirf::Vec<3>(1, 1, 1));
}

TEST_CASE("TimeFeature appends the time left and ends the episode at the horizon") {
  lirf::Rng rng(2);
  lirf::TimeFeature<lirf::History<Coin, 2>> env;  // Coin's horizon is 5
  auto o = env.reset(rng);
  CHECK(o == lirf::Vec<5>(0, 0, 0, 0, 1));
  for (int t = 1; t <= 4; ++t) {
    const auto s = env.step(lirf::Vec<1>(1));
    CHECK(s.observation[4] == doctest::Approx(1.0 - t / 5.0));
    CHECK_FALSE(s.terminal);
    CHECK(env.elapsed() == t);
  }
  const auto last = env.step(lirf::Vec<1>(1));
  CHECK(last.terminal);  // time is observed, so T is a true end
  CHECK(last.observation == lirf::Vec<5>(5, 5, 4, 4, 0));
  CHECK(env.observe() == last.observation);
  CHECK(lirf::frame(env) == lirf::Vec<2>(5, 5));
  // restore and resume start a new episode from the world as it is; the history refills too.
  o = env.restore(Coin::State(1, 1, 1));
  CHECK(o == lirf::Vec<5>(1, 1, 1, 1, 1));
  CHECK(env.success());
  env.step(lirf::Vec<1>(2));
  CHECK(env.resume(rng) == lirf::Vec<5>(3, 2, 3, 2, 1));
  CHECK(env.elapsed() == 0);
  // The probe gets a clock of its own (Coin's probe horizon is 2).
  auto probe = env.probe();
  static_assert(std::same_as<decltype(probe)::Observation, lirf::Vec<3>>);
  CHECK(probe.reset(rng) == lirf::Vec<3>(1, 1, 1));
  CHECK(probe.step(lirf::Vec<1>(0)).observation == lirf::Vec<3>(1, 1, 0.5f));
  CHECK(probe.step(lirf::Vec<1>(0)).terminal);
  CHECK(env.elapsed() == 0);
}

TEST_CASE("AttemptFeature counts the re-performs since the last reset, up to its cap") {
  using Env = lirf::TimeFeature<lirf::AttemptFeature<lirf::History<Coin, 2>, 2>, lirf::ProbeClock::none>;
  static_assert(lirf::InteractiveEnvironment<Env>);
  static_assert(std::same_as<Env::Observation, lirf::Vec<6>>);  // two frames, the attempt, the time left
  static_assert(std::same_as<lirf::FrameOf<Env>, lirf::Vec<2>>);  // the classifier does not see the count
  static_assert(std::same_as<lirf::ProbeOf<Env>::Observation, lirf::Vec<2>>);  // nor does the probe
  lirf::Rng rng(4);
  Env env;
  auto o = env.reset(rng);
  CHECK(o[4] == 0);
  CHECK(env.base().attempt() == 0);
  // Verify begins its first perform with resume() right after the reset: still a first try.
  CHECK(env.resume(rng)[4] == 0);
  env.step(lirf::Vec<1>(1));
  o = env.resume(rng);
  CHECK(o == lirf::Vec<6>(1, 1, 1, 1, 0.5f, 1));  // history refilled, first re-perform, clock restarted
  CHECK(env.resume(rng)[4] == 0.5f);  // no task step since: no new attempt
  CHECK(env.step(lirf::Vec<1>(1)).observation[4] == 0.5f);
  CHECK(env.resume(rng)[4] == 1);
  env.step(lirf::Vec<1>(1));
  CHECK(env.resume(rng)[4] == 1);  // capped at 2 of 2
  CHECK(env.base().attempt() == 2);
  // restore() moves the world (a probe episode, or putting it back after one): still a re-perform.
  o = env.restore(Coin::State(4, 0, 1));
  CHECK(o == lirf::Vec<6>(4, 0, 4, 0, 1, 1));
  CHECK(env.success());
  CHECK(env.reset(rng)[4] == 0);  // only a reset begins a first try
  CHECK(env.observe()[4] == 0);
}

// A dial that looks the same every quarter turn: it shows (x, sin 4 theta, cos 4 theta), and an
// action turns it by 0.3 a rad.
struct Dial {
  using Observation = lirf::Vec<3>;
  using Action = lirf::Vec<1>;
  using State = lirf::Vec<2>;  // theta, a success flag
  static constexpr int horizon = 50;
  State s = State::Zero();
  Observation reset(lirf::Rng&) { s << 0.1f, 0; return observe(); }
  lirf::Step<Observation> step(const Action& a) { s[0] += 0.3f * a[0]; return {observe(), 0, false}; }
  Observation observe() const { return Observation(7, std::sin(4 * s[0]), std::cos(4 * s[0])); }
  State state() const { return s; }
  Observation restore(const State& x) { s = x; return observe(); }
  bool success() const { return s[1] > 0.5f; }
  State sample_success(lirf::Rng&) { return State(0, 1); }
  struct Probe {
    Dial* world;
    using Observation = lirf::Vec<1>;
    using Action = lirf::Vec<1>;
    static constexpr int horizon = 2;
    Observation reset(lirf::Rng&) { return observe(); }
    lirf::Step<Observation> step(const Action&) { return {observe(), 0, false}; }
    Observation observe() const { return Observation(world->s[1]); }
  };
  Probe probe() { return Probe{this}; }
};

TEST_CASE("AngleOdometry sums an aliased angle's turning since the episode began") {
  using Env = lirf::TimeFeature<lirf::History<lirf::AngleOdometry<Dial, 1, 4>, 2>, lirf::ProbeClock::none>;
  static_assert(lirf::InteractiveEnvironment<Env>);
  static_assert(std::same_as<Env::Observation, lirf::Vec<9>>);  // two frames of (x, sin, cos, turned), the time left
  static_assert(std::same_as<lirf::FrameOf<Env>, lirf::Vec<3>>);  // the classifier does not see the count
  static_assert(std::same_as<lirf::ProbeOf<Env>::Observation, lirf::Vec<2>>);  // nor does the probe (its own two frames)
  lirf::Rng rng(5);
  Env env;
  const auto& odometer = env.base().base();
  auto o = env.reset(rng);
  CHECK(o[3] == 0);
  // Ten steps of 0.3 rad pass the dial's quarter-turn period (pi / 2) almost twice: one frame
  // cannot tell 3 rad from 3 - pi / 2, the count can.
  for (int t = 0; t < 10; ++t) o = env.step(lirf::Vec<1>(1)).observation;
  CHECK(odometer.turned() == doctest::Approx(3.0).epsilon(1e-5));
  CHECK(o[3] == doctest::Approx(3.0 / std::numbers::pi).epsilon(1e-5));
  CHECK(o[7] == doctest::Approx((3.0 - 0.3) / std::numbers::pi).epsilon(1e-5));  // the older frame's count
  for (int t = 0; t < 4; ++t) env.step(lirf::Vec<1>(-1));
  CHECK(odometer.turned() == doctest::Approx(1.8).epsilon(1e-5));  // turning back counts down
  CHECK(env.observe()[3] == doctest::Approx(1.8 / std::numbers::pi).epsilon(1e-5));
  // A re-perform, a restored world and a new episode each begin a count of their own.
  CHECK(env.resume(rng)[3] == 0);
  env.step(lirf::Vec<1>(1));
  CHECK(odometer.turned() == doctest::Approx(0.3).epsilon(1e-5));
  o = env.restore(Dial::State(1, 1));
  CHECK(o[3] == 0);
  CHECK(env.success());
  CHECK(env.state() == Dial::State(1, 1));  // the count is not part of the world's state
  env.step(lirf::Vec<1>(-1));
  CHECK(odometer.turned() == doctest::Approx(-0.3).epsilon(1e-5));
  CHECK(env.reset(rng)[3] == 0);
  // The limit the header names: a step of pi / 4 or more is read the short way round, a whole
  // period (pi / 2) off. Here 0.9 rad reads as 0.9 - pi / 2.
  lirf::AngleOdometry<Dial, 1, 4> fast;
  fast.reset(rng);
  fast.step(lirf::Vec<1>(3));
  CHECK(fast.turned() == doctest::Approx(0.9 - std::numbers::pi / 2).epsilon(1e-5));
}

TEST_CASE("AngleOdometry with OnResume carry goes on counting across a re-perform") {
  lirf::AngleOdometry<Dial, 1, 4, lirf::OdometryOnResume::carry> env;
  lirf::Rng rng(5);
  env.reset(rng);
  for (int t = 0; t < 7; ++t) env.step(lirf::Vec<1>(1));
  CHECK(env.turned() == doctest::Approx(2.1).epsilon(1e-5));
  // The probe has the world and turns the dial by 0.5 rad outside this wrapper; the re-perform
  // takes it back with the task policy's 2.1 rad and the probe's 0.5 in the count.
  env.base().s[0] += 0.5f;
  CHECK(env.resume(rng)[3] == doctest::Approx(2.6 / std::numbers::pi).epsilon(1e-5));
  env.step(lirf::Vec<1>(-1));
  CHECK(env.turned() == doctest::Approx(2.3).epsilon(1e-5));
  // A turn of pi / 4 or more while the probe had the world is read a whole period off, as a step
  // would be: 1.0 rad reads as 1.0 - pi / 2.
  env.base().s[0] += 1.0f;
  env.resume(rng);
  CHECK(env.turned() == doctest::Approx(2.3 + 1.0 - std::numbers::pi / 2).epsilon(1e-5));
  // restore() and reset() still begin a count of their own.
  CHECK(env.restore(Dial::State(1, 1))[3] == 0);
  env.step(lirf::Vec<1>(1));
  CHECK(env.reset(rng)[3] == 0);
}

TEST_CASE("TimeFeature with ProbeClock none hands out the wrapped world's probe view") {
  lirf::Rng rng(3);
  lirf::TimeFeature<lirf::History<Coin, 2>, lirf::ProbeClock::none> env;
  env.restore(Coin::State(1, 1, 1));
  env.step(lirf::Vec<1>(2));
  auto probe = env.probe();
  static_assert(std::same_as<decltype(probe)::Observation, lirf::Vec<2>>);
  CHECK(probe.reset(rng) == lirf::Vec<2>(1, 1));  // the probe's own two frames, no time entry
  const auto s = probe.step(lirf::Vec<1>(0));
  CHECK(s.observation == lirf::Vec<2>(1, 1));
  CHECK_FALSE(s.terminal);  // the probe loop, not a clock, ends the probe episode
  CHECK(env.elapsed() == 1);  // probing does not touch the task clock
}
