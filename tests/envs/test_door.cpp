#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "lirf/core/angle_odometry.hpp"
#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/envs/bullet/door.hpp"

using lirf::Rng;
using lirf::Scalar;
using lirf::envs::DoorClose;
using lirf::envs::DoorGrasp;
using lirf::envs::DoorLock;
using lirf::envs::DoorLockExpert;
using lirf::envs::DoorLockScriptedProbe;

namespace {

constexpr double deg = std::numbers::pi / 180;

template <class V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(a.data(), b.data(), sizeof(Scalar) * std::size_t(a.size())) == 0;
}

// A closed door with the latch at `theta`, the hand in front of it.
DoorLock::State closed_door(double theta_deg) {
  const bool in_window = std::abs(theta_deg) < 40;
  return DoorLock::make_state(btVector3(btScalar(0.03), btScalar(-0.01), btScalar(0.02)), 0,
                              theta_deg * deg, btVector3(btScalar(-0.05), btScalar(-0.3), 0), 0, 0,
                              in_window);
}

// Runs the scripted probe from the current world for the probe's horizon; returns the
// largest door opening seen.
double scripted_pull(DoorLock& world, Rng& rng) {
  DoorLockScriptedProbe probe_policy;
  auto probe = world.probe();
  auto o = probe.reset(rng);
  double widest = world.door_angle();
  for (int t = 0; t < DoorLock::Probe::horizon; ++t) {
    o = probe.step(probe_policy.act(o, rng, true)).observation;
    widest = std::max(widest, world.door_angle());
  }
  return widest;
}

// Expert actions with some noise, so trajectories push, grasp, turn and release.
std::vector<DoorLock::Action> noisy_expert_actions(DoorLock& world, Rng& rng, int n) {
  DoorLockExpert expert;
  std::vector<DoorLock::Action> actions;
  for (int t = 0; t < n; ++t) {
    DoorLock::Action a = expert.act(world, rng);
    for (int i = 0; i < 4; ++i) a[i] += Scalar(0.2 * rng.normal());
    actions.push_back(a);
    world.step(a);
  }
  return actions;
}

}  // namespace

TEST_CASE("door observation aliases latch angles 90 degrees apart") {
  DoorLock world;
  const DoorLock::State locked = closed_door(10);
  // The same instance with the latch turned by exactly 90 degrees about its axle: the knob's
  // x axis becomes its old z axis and z becomes -x (columns of the row-major basis).
  DoorLock::State unlocked = locked;
  for (int r = 0; r < 3; ++r) {
    auto& b = unlocked.knob.basis;
    const btScalar x = b[3 * r + 0], z = b[3 * r + 2];
    b[3 * r + 0] = z;
    b[3 * r + 2] = -x;
  }
  unlocked.locked = false;

  const DoorLock::Observation o_locked = world.restore(locked);
  const auto p_locked = world.probe().observe();
  CHECK(world.success());
  CHECK(world.latch_angle() == doctest::Approx(10 * deg).epsilon(1e-5));
  const DoorLock::Observation o_unlocked = world.restore(unlocked);
  const auto p_unlocked = world.probe().observe();
  CHECK_FALSE(world.success());
  CHECK(world.latch_angle() == doctest::Approx(100 * deg).epsilon(1e-5));
  CHECK(same_bits(o_locked, o_unlocked));
  CHECK(same_bits(p_locked, p_unlocked));
  // The cross encoding itself is continuous: sin 4θ, cos 4θ.
  CHECK(o_locked[15] == doctest::Approx(std::sin(40 * deg)).epsilon(1e-5));
  CHECK(o_locked[16] == doctest::Approx(std::cos(40 * deg)).epsilon(1e-5));
}

TEST_CASE("scripted probe pulls open an unlocked door but not a locked one") {
  DoorLock world;
  Rng rng(7);
  for (double theta : {100.0, 170.0, -60.0, 45.0}) {
    world.restore(closed_door(theta));
    REQUIRE_FALSE(world.success());
    const double widest = scripted_pull(world, rng);
    CAPTURE(theta);
    CHECK(widest > 15 * deg);
  }
  for (double theta : {10.0, -35.0, 35.0, 0.0}) {
    world.restore(closed_door(theta));
    REQUIRE(world.success());
    const double widest = scripted_pull(world, rng);
    CAPTURE(theta);
    CHECK(widest < 3 * deg);
    CHECK(world.success());
  }
}

TEST_CASE("locked door holds 400 N at the handle and an unlocked one gives way to 20 N") {
  DoorLock world;
  const DoorLock::Action still = DoorLock::Action::Zero();
  world.restore(closed_door(5));
  double widest = 0;
  for (int t = 0; t < 20; ++t) {
    world.load_handle({0, -400, 0});
    world.step(still);
    widest = std::max(widest, world.door_angle());
  }
  CHECK(widest < 3 * deg);
  CHECK(world.success());

  world.restore(closed_door(120));
  for (int t = 0; t < 20; ++t) {
    world.load_handle({0, -20, 0});
    world.step(still);
  }
  CHECK(world.door_angle() > 15 * deg);
}

TEST_CASE("scripted expert closes and locks the door from random starts") {
  DoorLock world;
  DoorLockExpert expert;
  int locked = 0;
  const int episodes = 50;
  for (int seed = 0; seed < episodes; ++seed) {
    Rng rng(1000 + seed);
    world.reset(rng);
    CHECK(world.door_angle() > 9 * deg);
    CHECK(world.latch_angle() > 90 * deg);
    CHECK_FALSE(world.success());
    for (int t = 0; t < DoorLock::horizon; ++t) world.step(expert.act(world, rng));
    locked += world.success();
  }
  MESSAGE("expert locked " << locked << " of " << episodes);
  CHECK(locked >= 45);
}

// The latch's angle unwrapped from where tracking began: the ground truth a knob count must match.
// update() reads the latch after a step and returns how far it turned.
struct LatchTracker {
  const DoorLock& door;
  double latch = door.latch_angle(), unwrapped = 0;
  double update() {
    const double step = std::remainder(door.latch_angle() - latch, 2 * std::numbers::pi);
    latch = door.latch_angle();
    unwrapped += step;
    return step;
  }
};

// AngleOdometry reads the knob's turning from its aliased frames, which is right only while the
// knob turns by less than 45 degrees a step; the world's roll servo bounds it at about 34.
TEST_CASE("the task policy's knob count follows the latch under random and expert actions") {
  lirf::AngleOdometry<DoorLock, 15, 4> world;
  DoorLockExpert expert;
  double fastest = 0, worst_error = 0;
  for (int episode = 0; episode < 40; ++episode) {
    Rng rng(2000 + episode);
    world.reset(rng);
    const DoorLock& door = world.base();
    LatchTracker latch{door};
    for (int t = 0; t < DoorLock::horizon; ++t) {
      DoorLock::Action a = expert.act(door, rng);
      for (int i = 0; i < a.size(); ++i)
        a[i] = episode % 2 ? Scalar(rng.uniform(-1, 1)) : std::clamp(a[i] + Scalar(0.3 * rng.normal()), Scalar(-1), Scalar(1));
      world.step(a);
      fastest = std::max(fastest, std::abs(latch.update()));
      worst_error = std::max(worst_error, std::abs(world.turned() - latch.unwrapped));
    }
  }
  MESSAGE("fastest knob step " << fastest / deg << " degrees; largest count error " << worst_error / deg << " degrees");
  CHECK(fastest < 40 * deg);
  CHECK(worst_error < 0.5 * deg);
}

// Door locking's task policy carries its count across Verify's re-perform (OdometryOnResume::carry):
// the probe's steps bypass the wrapper, so the count is right only if the probe and the hand's
// return to its start pose turn the knob by less than 45 degrees in all. The scripted probe grips
// the pull handle, not the knob.
TEST_CASE("the knob count carried across a probe run and a re-perform follows the latch") {
  lirf::AngleOdometry<DoorLock, 15, 4, lirf::OdometryOnResume::carry> world;
  DoorLockExpert expert;
  double worst_error = 0, largest_probe_turn = 0;
  for (int episode = 0; episode < 12; ++episode) {
    Rng rng(3000 + episode);
    world.reset(rng);
    const DoorLock& door = world.base();
    LatchTracker latch{door};
    for (int attempt = 0; attempt < 2; ++attempt) {
      // A task episode cut short at a random step, so that some attempts end mid-turn.
      const int steps = 10 + static_cast<int>(rng.uniform(0, DoorLock::horizon - 10));
      for (int t = 0; t < steps; ++t) {
        world.step(expert.act(door, rng));
        latch.update();
      }
      scripted_pull(world.base(), rng);
      const double before = latch.unwrapped;
      world.resume(rng);
      latch.update();
      largest_probe_turn = std::max(largest_probe_turn, std::abs(latch.unwrapped - before));
      worst_error = std::max(worst_error, std::abs(world.turned() - latch.unwrapped));
    }
  }
  MESSAGE("largest knob turn over a probe run and the hand-back " << largest_probe_turn / deg
                                                                  << " degrees; largest count error " << worst_error / deg);
  CHECK(largest_probe_turn < 40 * deg);
  CHECK(worst_error < 0.5 * deg);
}

TEST_CASE("restore then replay is bit-identical in the same and in a fresh world") {
  DoorLock world;
  Rng rng(42);
  world.reset(rng);
  // Take states mid-way: while pushing the door, while holding the knob, after locking.
  for (int split : {4, 9, 14, 20}) {
    Rng run(split);
    world.reset(run);
    noisy_expert_actions(world, run, split);
    const DoorLock::State s = world.state();
    const auto actions = noisy_expert_actions(world, run, 25);
    std::vector<DoorLock::Observation> original;
    {
      // Re-run the tail from the state in the same world and record it.
      world.restore(s);
      for (const auto& a : actions) original.push_back(world.step(a).observation);
    }
    DoorLock other;
    other.restore(s);
    CHECK(other.state() == s);
    bool identical = true;
    for (std::size_t t = 0; t < actions.size(); ++t)
      identical = identical && same_bits(other.step(actions[t]).observation, original[t]);
    CAPTURE(split);
    CHECK(identical);
  }
}

TEST_CASE("restored trajectory matches the uninterrupted one") {
  // Stronger than replay: the world that never left memory and the rebuilt one agree, even
  // when the state is taken while the hand pushes the door (a live contact) or holds the knob.
  DoorLockExpert expert;
  for (int seed = 0; seed < 10; ++seed) {
    DoorLock world;
    Rng rng(seed);
    world.reset(rng);
    const double start = world.door_angle();
    const bool at_knob = seed % 2 == 1;
    for (int t = 0; t < 40; ++t) {
      const bool pushing = std::abs(world.door_angle() - start) > 0.01;
      if ((!at_knob && pushing) || (at_knob && world.grasp() == DoorGrasp::knob)) break;
      world.step(expert.act(world, rng));
    }
    const DoorLock::State s = world.state();
    DoorLock copy;
    copy.restore(s);
    Rng noise(100 + seed);
    bool identical = true;
    for (int t = 0; t < 30; ++t) {
      DoorLock::Action a = expert.act(world, noise);
      a[0] += Scalar(0.3 * noise.normal());
      identical = identical && same_bits(world.step(a).observation, copy.step(a).observation);
    }
    CAPTURE(seed);
    CHECK(identical);
    CHECK(world.state() == copy.state());
  }
}

TEST_CASE("same seed and actions give the same trajectory") {
  DoorLock fresh, used;
  Rng warmup(5);
  for (int i = 0; i < 20; ++i) {  // a world object that has been rebuilt many times
    used.reset(warmup);
    used.step(DoorLock::Action::Constant(Scalar(0.5)));
  }
  Rng r1(77), r2(77);
  CHECK(same_bits(fresh.reset(r1), used.reset(r2)));
  Rng actions(3);
  bool identical = true;
  for (int t = 0; t < 60; ++t) {
    DoorLock::Action a;
    for (int i = 0; i < 5; ++i) a[i] = Scalar(actions.uniform(-1.2, 1.2));
    const auto s1 = fresh.step(a), s2 = used.step(a);
    identical = identical && same_bits(s1.observation, s2.observation) && s1.reward == s2.reward;
  }
  CHECK(identical);
  CHECK(fresh.state() == used.state());
}

TEST_CASE("non-finite actions throw lirf::Error naming the component") {
  DoorLock world;
  DoorLock::Action a = DoorLock::Action::Zero();
  a[3] = std::nanf("");
  try {
    world.step(a);
    FAIL("no throw");
  } catch (const lirf::Error& e) {
    CHECK(std::string(e.what()).find("roll") != std::string::npos);
    CHECK(e.value() == "nan");
  }
  a[3] = 0;
  a[0] = std::numeric_limits<Scalar>::infinity();
  CHECK_THROWS_AS(world.probe().step(a), lirf::Error);
  // Out-of-range actions are clipped, not rejected.
  DoorLock::Action big = DoorLock::Action::Constant(5);
  big[4] = -5;
  CHECK_NOTHROW(world.step(big));
  CHECK(world.observe()[5] == -1);
}

TEST_CASE("sample_success gives varied locked instances") {
  DoorLock world;
  Rng rng(11);
  double lo = 1e9, hi = -1e9, frame_lo = 1e9, frame_hi = -1e9;
  for (int i = 0; i < 100; ++i) {
    const DoorLock::State s = world.sample_success(rng);
    world.restore(s);
    CHECK(world.success());
    CHECK(world.door_closed());
    lo = std::min(lo, world.latch_angle());
    hi = std::max(hi, world.latch_angle());
    frame_lo = std::min(frame_lo, double(s.frame[0]));
    frame_hi = std::max(frame_hi, double(s.frame[0]));
    if (i % 10 == 0) {  // and it stays locked when left alone
      for (int t = 0; t < 5; ++t) world.step(DoorLock::Action::Zero());
      CHECK(world.success());
    }
  }
  CHECK(lo < -30 * deg);
  CHECK(hi > 30 * deg);
  CHECK(hi < 40 * deg);
  CHECK(frame_hi - frame_lo > 0.1);
}

TEST_CASE("DoorClose succeeds when the door is closed whatever the latch") {
  DoorClose world;
  Rng rng(2);
  world.reset(rng);
  CHECK_FALSE(world.success());
  world.restore(closed_door(120));  // closed, not locked
  CHECK(world.success());
  CHECK(world.step(DoorClose::Action::Zero()).reward == 1);
  DoorLock lock;
  lock.restore(closed_door(120));
  CHECK_FALSE(lock.success());
  CHECK(lock.step(DoorLock::Action::Zero()).reward == 0);
  for (int i = 0; i < 20; ++i) {
    world.restore(world.sample_success(rng));
    CHECK(world.success());
  }
  // The expert's closing phase solves it too.
  DoorLockExpert expert;
  world.reset(rng);
  for (int t = 0; t < DoorClose::horizon; ++t) world.step(expert.act(world, rng));
  CHECK(world.success());
}

TEST_CASE("probe reset moves only the robot") {
  DoorLock world;
  Rng rng(9);
  world.reset(rng);
  DoorLockExpert expert;
  for (int t = 0; t < 12; ++t) world.step(expert.act(world, rng));  // door moving or grasped
  const DoorLock::State before = world.state();
  const auto o = world.probe().reset(rng);
  const DoorLock::State after = world.state();
  CHECK(after.leaf == before.leaf);
  CHECK(after.knob == before.knob);
  CHECK(after.frame == before.frame);
  CHECK(after.locked == before.locked);
  CHECK(after.grasp == DoorGrasp::none);
  CHECK(o[6] == 0);
  // The probe's hand starts within grasp reach of the pull handle.
  CHECK((o.head<3>() - world.handle_position()).norm() < Scalar(DoorLock::reach));
  // The probe sees the handle, the task sees the knob.
  CHECK(o.segment<3>(12).isApprox(world.handle_position()));
  CHECK(world.observe().segment<3>(12).isApprox(world.knob_position()));
}

// The paper's IRF robot has a fixed handle of its own "so that it will not affect the state of
// the latch": the probe's grip takes the handle, never the knob, which the task's grip takes.
TEST_CASE("the probe's grip takes the handle but never the knob") {
  DoorLock world;
  Rng rng(12);
  world.restore(closed_door(10));  // locked
  REQUIRE(world.locked());
  const auto knob = world.knob_position();
  const btVector3 at_knob(knob[0], knob[1] - Scalar(0.04), knob[2]);
  const DoorLock::State start =
      DoorLock::make_state(btVector3(btScalar(0.03), btScalar(-0.01), btScalar(0.02)), 0, 10 * deg, at_knob, 0, 0, true);
  DoorLock::Action grip_and_roll = DoorLock::Action::Zero();
  grip_and_roll[3] = 1;  // roll as fast as the servo goes
  grip_and_roll[4] = 1;
  // The task robot at the knob takes it and turns the latch out of the window.
  world.restore(start);
  world.step(grip_and_roll);
  CHECK(world.grasp() == DoorGrasp::knob);
  for (int t = 0; t < 3; ++t) world.step(grip_and_roll);
  CHECK(std::abs(world.latch_angle() - 10 * deg) > 30 * deg);
  CHECK_FALSE(world.locked());
  // The probe at the same place grips nothing, rolls in vain, and the door stays locked.
  world.restore(start);
  auto probe = world.probe();
  for (int t = 0; t < 4; ++t) probe.step(grip_and_roll);
  CHECK(world.grasp() == DoorGrasp::none);
  CHECK(world.latch_angle() == doctest::Approx(10 * deg).epsilon(0.05));
  CHECK(world.locked());
}

TEST_CASE("resume after the probe brings the task hand home and keeps door and latch") {
  DoorLock world;
  Rng rng(10);
  world.restore(closed_door(120));  // unlocked: the probe's pull opens it
  const double widest = scripted_pull(world, rng);
  REQUIRE(widest > 5 * deg);
  REQUIRE(world.grasp() == DoorGrasp::handle);  // the scripted probe is still holding on
  const DoorLock::State before = world.state();
  const double latch = world.latch_angle(), opening = world.door_angle();
  const auto o = lirf::resume(world, rng);
  const DoorLock::State after = world.state();
  CHECK(after.leaf == before.leaf);
  CHECK(after.knob == before.knob);
  CHECK(after.frame == before.frame);
  CHECK(after.locked == before.locked);
  CHECK(world.latch_angle() == doctest::Approx(latch).epsilon(1e-9));
  CHECK(world.door_angle() == doctest::Approx(opening).epsilon(1e-9));
  CHECK_FALSE(world.locked());
  CHECK(after.grasp == DoorGrasp::none);
  CHECK(o[6] == 0);
  // The hand is back within the reset jitter of its start pose, upright and at rest.
  for (int i = 0; i < 3; ++i)
    CHECK(std::abs(o[i] - DoorLock::hand_start[i]) <= DoorLock::hand_jitter + 1e-6);
  CHECK(o[3] == doctest::Approx(0));
  CHECK(o[4] == doctest::Approx(1));
  CHECK(after.hand.linear_velocity == std::array<btScalar, 3>{});
  // Wrappers restart from it (history refilled, clock at the start).
  lirf::TimeFeature<lirf::History<DoorLock, 2>> wrapped;
  wrapped.restore(before);
  const auto w = lirf::resume(wrapped, rng);
  CHECK(w[17 + 6] == 0);
  CHECK(w.segment<17>(0) == w.segment<17>(17));
  CHECK(w[34] == 1);
}

TEST_CASE("reset starts the hand clear of the open door") {
  DoorLock world;
  for (int seed = 0; seed < 100; ++seed) {
    Rng rng(seed);
    world.reset(rng);
    const double phi = world.door_angle();
    world.step(DoorLock::Action::Zero());
    CAPTURE(seed);
    CHECK(world.door_angle() == doctest::Approx(phi).epsilon(1e-6));
  }
}

TEST_CASE("over-turning the latch unlocks the door") {
  DoorLock world;
  world.restore(closed_door(0));
  REQUIRE(world.success());
  // Grasp the knob and keep turning counter-clockwise: past 40 degrees the bolt withdraws.
  const auto knob = world.knob_position();
  DoorLock::Action a = DoorLock::Action::Zero();
  for (int t = 0; t < 25 && world.grasp() == DoorGrasp::none; ++t) {
    const lirf::Vec<3> d = (knob - world.hand_position()) / Scalar(0.04);
    for (int i = 0; i < 3; ++i) a[i] = std::clamp(d[i], Scalar(-1), Scalar(1));
    a[4] = d.norm() < Scalar(0.5) ? 1 : 0;
    world.step(a);
  }
  REQUIRE(world.grasp() == DoorGrasp::knob);
  a << 0, 0, 0, 1, 1;
  double turned = 0;
  for (int t = 0; t < 4; ++t) {
    const double before = world.latch_angle();
    world.step(a);
    turned = std::max(turned, world.latch_angle() - before);
  }
  CHECK(turned > 10 * deg);  // a full roll turns the latch by a decent amount per step
  CHECK(world.latch_angle() > 40 * deg);
  CHECK_FALSE(world.success());
}

TEST_CASE("the probe does not see the latch") {
  DoorLock a, b;
  a.restore(closed_door(10));
  b.restore(closed_door(55));
  // The task view shows the cross turned by 45 degrees ...
  CHECK((a.observe().tail<2>() - b.observe().tail<2>()).norm() > 1);
  // ... the probe's view is the same for both: it has to pull to tell them apart.
  const auto pa = a.probe().observe(), pb = b.probe().observe();
  CHECK(pa.tail<2>().isZero());
  CHECK(same_bits(pa, pb));
  CHECK(pa.head<12>() == a.observe().head<12>());
  CHECK(pa.segment<3>(12).isApprox(a.handle_position()));
}
