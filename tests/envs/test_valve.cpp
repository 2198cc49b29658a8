#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "lirf/core/history.hpp"
#include "lirf/envs/bullet/valve.hpp"

using lirf::Rng;
using lirf::envs::ScrewValve;
using lirf::envs::ScrewValveExpert;
using lirf::envs::ScrewValveGait;
using lirf::envs::ScrewValveScriptedProbe;
using State = ScrewValve::State;

static_assert(lirf::InteractiveEnvironment<lirf::History<ScrewValve, 4>>);

namespace {

ScrewValve::Action random_action(Rng& rng) {
  ScrewValve::Action a;
  for (int j = 0; j < ScrewValve::num_joints; ++j) a[j] = lirf::Scalar(rng.uniform(-1, 1));
  return a;
}

// Runs the scripted probe from a probe reset; returns the valve's turn and the probe's
// observations (the reset one first).
double scripted_probe(ScrewValve& w, Rng& rng, std::vector<ScrewValve::Observation>* seen = nullptr) {
  ScrewValveScriptedProbe policy;
  auto probe = w.probe();
  auto o = probe.reset(rng);
  policy.begin_episode();
  const double start = w.state().valve_angle;
  if (seen) seen->push_back(o);
  for (int t = 0; t < ScrewValve::Probe::horizon; ++t) {
    o = probe.step(policy.act(o, rng, true)).observation;
    if (seen) seen->push_back(o);
  }
  return w.state().valve_angle - start;
}

}  // namespace

TEST_CASE("valve resets loose near zero with the claw at rest") {
  ScrewValve w;
  Rng rng(1);
  for (int e = 0; e < 20; ++e) {
    const auto o = w.reset(rng);
    const State s = w.state();
    CHECK(std::abs(s.valve_angle) <= ScrewValve::start_range);
    CHECK_FALSE(s.engaged);
    CHECK_FALSE(w.success());
    CHECK(o[1] == doctest::Approx(ScrewValve::home[1]));
    CHECK(o[ScrewValve::num_joints] == doctest::Approx(std::sin(4 * s.valve_angle)));
    CHECK(o[ScrewValve::num_joints + 1] == doctest::Approx(std::cos(4 * s.valve_angle)));
  }
}

TEST_CASE("valve scripted turning gait tightens the valve from random starts") {
  ScrewValve w;
  ScrewValveExpert expert;
  Rng rng(2);
  const int episodes = 20;
  int tightened = 0, steps_to_tight = 0;
  for (int e = 0; e < episodes; ++e) {
    w.reset(rng);
    expert.begin_episode();
    int first = -1;
    for (int t = 0; t < ScrewValve::horizon; ++t) {
      const auto step = w.step(expert.act(w, rng));
      CHECK_FALSE(step.terminal);
      if (step.reward == 1 && first < 0) first = t + 1;
      if (first > 0) CHECK(step.reward == 1);  // the screw stays tight
    }
    if (w.success()) {
      ++tightened;
      steps_to_tight += first;
      CHECK(w.state().valve_angle == doctest::Approx(ScrewValve::tightened).epsilon(0.01));
    }
  }
  const double mean_steps = double(steps_to_tight) / std::max(tightened, 1);
  MESSAGE("tightened ", tightened, "/", episodes, " in ", mean_steps, " control steps on average");
  CHECK(tightened == episodes);
  CHECK(mean_steps >= 10);  // 180 degrees: a useful amount per step, not a single flick
  CHECK(mean_steps <= 30);
}

TEST_CASE("valve doing nothing leaves a loose valve loose") {
  ScrewValve w;
  Rng rng(3);
  w.reset(rng);
  const auto rest = ScrewValve::action_for({0, -0.55, 0, 0, -0.55, 0, 0, -0.55, 0});
  for (int t = 0; t < ScrewValve::horizon; ++t) CHECK(w.step(rest).reward == 0);
  CHECK_FALSE(w.success());
}

TEST_CASE("valve locked motor holds against the claw in both directions") {
  ScrewValve w;
  Rng rng(4);
  for (int direction : {+1, -1}) {
    w.restore(w.sample_success(rng));
    double worst = 0;  // the hold pulls back to the tight angle, so watch every step
    for (int t = 0; t < 40; ++t) {
      w.step(ScrewValveGait::action(t, direction));
      worst = std::max(worst, std::abs(w.state().valve_angle - ScrewValve::tightened));
    }
    CHECK(w.success());
    CHECK(worst < 0.01);
  }
}

TEST_CASE("valve counter-clockwise scripted probe turns a loose valve and not a locked one") {
  ScrewValve w;
  Rng rng(5);
  const int trials = 10;
  for (int i = 0; i < trials; ++i) {
    // Loose: somewhere along a partial tightening.
    w.reset(rng);
    ScrewValveExpert expert;
    const int steps = int(rng.index(12));
    for (int t = 0; t < steps; ++t) w.step(expert.act(w, rng));
    REQUIRE_FALSE(w.success());
    std::vector<ScrewValve::Observation> loose;
    const double turned = scripted_probe(w, rng, &loose);
    CHECK(turned < -1.0);  // counter-clockwise, by more than 57 degrees
    // ... and still turning at the end, where a history sees it.
    CHECK((loose.back().tail<2>() - loose[loose.size() - 3].tail<2>()).norm() > 0.05);
    // Locked: does not move, and the valve part of the observation stays put.
    w.restore(w.sample_success(rng));
    std::vector<ScrewValve::Observation> locked;
    CHECK(std::abs(scripted_probe(w, rng, &locked)) < 0.01);
    CHECK(w.success());
    for (const auto& o : locked) CHECK((o.tail<2>() - locked.front().tail<2>()).norm() < 0.02);
  }
}

TEST_CASE("valve observations alias angles a quarter turn apart") {
  ScrewValve w;
  Rng rng(6);
  for (int i = 0; i < 10; ++i) {
    State s = w.sample_success(rng);
    s.engaged = false;
    s.valve_angle = lirf::Scalar(rng.uniform(-3.0, 3.0));
    const auto base = w.restore(s);
    for (int k : {1, 2, -1, 3}) {
      State t = s;
      t.valve_angle = lirf::Scalar(s.valve_angle + k * std::numbers::pi / 2);
      const auto o = w.restore(t);
      // The same up to float rounding of the angle itself.
      CHECK((o - base).cwiseAbs().maxCoeff() < 2e-6);
    }
    // Half a turn away and tight looks the same as loose: only interaction tells.
    State tight = s;
    tight.valve_angle = lirf::Scalar(s.valve_angle + std::numbers::pi);
    tight.engaged = true;
    CHECK((w.restore(tight) - base).cwiseAbs().maxCoeff() < 2e-6);
    // An eighth of a turn is plainly visible.
    State off = s;
    off.valve_angle = lirf::Scalar(s.valve_angle + std::numbers::pi / 4);
    CHECK((w.restore(off) - base).norm() > 1.0);
  }
}

TEST_CASE("valve restore then replay is bit identical") {
  ScrewValve w;
  Rng rng(7);
  w.reset(rng);
  ScrewValveExpert expert(0.0);
  for (int t = 0; t < 7; ++t) w.step(expert.act(w, rng));  // mid-turn, fingers on the prongs
  const State s = w.state();
  Rng actions_rng(8);
  std::vector<ScrewValve::Action> actions;
  for (int t = 0; t < 12; ++t) actions.push_back(t % 2 ? random_action(actions_rng) : expert.act(w, rng));
  const auto run = [&](ScrewValve& env) {
    std::vector<ScrewValve::Observation> out;
    for (const auto& a : actions) out.push_back(env.step(a).observation);
    auto probe = env.probe();
    Rng probe_rng(9);
    out.push_back(probe.reset(probe_rng));
    for (int t = 0; t < 4; ++t) out.push_back(probe.step(actions[t]).observation);
    return out;
  };
  const auto first = run(w);
  const State end = w.state();
  w.restore(s);
  CHECK(w.state() == s);
  CHECK(run(w) == first);
  CHECK(w.state() == end);
  ScrewValve other;
  other.restore(s);
  CHECK(run(other) == first);
  // Same seed, same actions from reset: the same trajectory.
  ScrewValve a, b;
  Rng ra(10), rb(10);
  CHECK(a.reset(ra) == b.reset(rb));
  for (const auto& act : actions) CHECK(a.step(act).observation == b.step(act).observation);
}

TEST_CASE("valve rejects a NaN action and clips out-of-range ones") {
  ScrewValve w;
  Rng rng(11);
  w.reset(rng);
  const State s = w.state();
  ScrewValve::Action bad = ScrewValve::Action::Zero();
  bad[4] = std::nanf("");
  try {
    w.step(bad);
    FAIL("no throw");
  } catch (const lirf::Error& e) {
    CHECK(std::string(e.what()).find("action[4] (finger 1 proximal flexion)") != std::string::npos);
    CHECK(e.where() == "ScrewValve::step");
  }
  bad[4] = -INFINITY;
  CHECK_THROWS_AS(w.probe().step(bad), lirf::Error);
  CHECK(w.state() == s);  // a rejected action does nothing
  ScrewValve::Action big = random_action(rng) * 4.0f;
  const auto clipped = w.step(big).observation;
  w.restore(s);
  CHECK(w.step(big.cwiseMax(-1.0f).cwiseMin(1.0f)).observation == clipped);
}

TEST_CASE("valve joints stay within the ROBEL limits and the speed limit") {
  ScrewValve w;
  Rng rng(12);
  w.reset(rng);
  for (int t = 0; t < 200; ++t) {
    const auto o = w.step(random_action(rng)).observation;
    for (int j = 0; j < ScrewValve::num_joints; ++j)
      CHECK(std::abs(o[j]) <= ScrewValve::joint_limit[j % 3] + 0.05);
  }
  // In free motion (fingers open, nothing touched) the servos run at their speed limit: a
  // 0.48 rad abduction takes longer than one 0.1 s control step.
  w.reset(rng);
  const double open = ScrewValve::home[1];
  w.step(ScrewValve::action_for({0.48, open, 0, 0.48, open, 0, 0.48, open, 0}));
  for (int f = 0; f < ScrewValve::num_fingers; ++f) {
    const double v = w.state().joint_velocity[3 * f];
    CHECK(v <= ScrewValve::max_speed * 1.02);
    CHECK(v > 1.0);  // still on its way
    const double travelled = w.observe()[3 * f];  // from 0, at most max_speed * 0.1 s
    CHECK(travelled <= ScrewValve::max_speed * 0.1 + 0.005);
    CHECK(travelled >= 0.3);
  }
  // A full-range target is reached within a few control steps.
  const auto a = ScrewValve::action_for({0.4, -0.8, 1.2, 0.4, -0.8, 1.2, 0.4, -0.8, 1.2});
  for (int t = 0; t < 5; ++t) w.step(a);
  CHECK(w.observe()[2] == doctest::Approx(1.2).epsilon(0.02));
  CHECK(w.observe()[3] == doctest::Approx(0.4).epsilon(0.02));
}

TEST_CASE("valve probe reset and task resume move only the claw") {
  for (const bool task : {false, true}) {
    CAPTURE(task);
    ScrewValve w;
    Rng rng(13);
    w.reset(rng);
    for (int t = 0; t < 6; ++t) w.step(random_action(rng));
    const State before = w.state();
    const auto o = task ? lirf::resume(w, rng) : w.probe().reset(rng);
    const State after = w.state();
    CHECK(after.valve_angle == before.valve_angle);
    CHECK(after.valve_velocity == before.valve_velocity);
    CHECK(after.engaged == before.engaged);
    for (int j = 0; j < ScrewValve::num_joints; ++j) {
      CHECK(o[j] == doctest::Approx(ScrewValve::home[j % 3]));
      CHECK(after.joint_velocity[j] == 0);
    }
  }
}

TEST_CASE("valve sampled successes are tight and vary") {
  ScrewValve w;
  Rng rng(14);
  std::vector<ScrewValve::Observation> seen;
  for (int i = 0; i < 20; ++i) {
    const State s = w.sample_success(rng);
    seen.push_back(w.restore(s));
    CHECK(w.success());
    for (int t = 0; t < 5; ++t) CHECK(w.step(random_action(rng)).reward == 1);
  }
  CHECK(seen.front() != seen.back());
}

TEST_CASE("valve history tells a turning valve from a locked one") {
  lirf::History<ScrewValve, 3> h;
  Rng rng(15);
  h.reset(rng);
  auto probe = h.probe();
  ScrewValveScriptedProbe policy;
  const auto frames_differ = [&](const auto& stack) {
    constexpr int d = lirf::dim_v<ScrewValve::Observation>;
    return (stack.template segment<2>(d - 2) - stack.template segment<2>(2 * d - 2)).norm() > 0.05;
  };
  auto o = probe.reset(rng);
  policy.begin_episode();
  for (int t = 0; t < ScrewValve::Probe::horizon; ++t)
    o = probe.step(policy.act(h.base().observe(), rng, true)).observation;
  CHECK(frames_differ(o));
  h.restore(h.sample_success(rng));
  auto locked_probe = h.probe();
  o = locked_probe.reset(rng);
  policy.begin_episode();
  for (int t = 0; t < ScrewValve::Probe::horizon; ++t)
    o = locked_probe.step(policy.act(h.base().observe(), rng, true)).observation;
  CHECK_FALSE(frames_differ(o));
}

TEST_CASE("valve restore rejects a non-finite state") {
  ScrewValve w;
  Rng rng(16);
  State s = w.sample_success(rng);
  s.joint_velocity[7] = INFINITY;
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
  s = w.sample_success(rng);
  s.valve_angle = std::nanf("");
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
}
