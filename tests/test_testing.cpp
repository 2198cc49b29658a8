// Unit tests of include/lirf/testing.hpp (the toy world and the test helpers)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("MiniDoor aliases the latch modulo 90 degrees and only a locked door holds") {
  MiniDoor a, b;
  a.restore(MiniDoor::State(0, 5 * deg));
  b.restore(MiniDoor::State(0, 95 * deg));
  CHECK((a.observe() - b.observe()).norm() < 1e-6f);
  CHECK(a.success());
  CHECK_FALSE(b.success());
  // The probe's pull opens the unlocked door and not the locked one.
  auto pa = a.probe();
  auto pb = b.probe();
  pa.step(Vec<1>(0.7f));
  pb.step(Vec<1>(0.7f));
  CHECK(a.state()[0] == 0.0);
  CHECK(b.state()[0] == doctest::Approx(0.3));
  CHECK(a.success());
  // A yank rattles a locked latch loose, 15 degrees per step.
  for (int i = 0; i < 3; ++i) pa.step(Vec<1>(1.0f));
  CHECK_FALSE(a.success());
  CHECK(a.state()[1] == doctest::Approx(50 * deg));
  // The task turns 30 degrees per step and locks from the starting alias in three turns.
  MiniDoor w;
  w.restore(MiniDoor::State(0.5, 90 * deg));
  for (int i = 0; i < 3; ++i) w.step(Vec<2>(1.0f, -1.0f));
  CHECK(w.success());
  CHECK_THROWS_AS(w.restore(MiniDoor::State(2.0, 0)), lirf::Error);
}

TEST_CASE("SuccessGuard throws while armed and counts every call") {
  GuardedWorld env;
  env.restore(MiniDoor::State(0, 0));
  CHECK(env.success());
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_THROWS_WITH_AS(env.success(), doctest::Contains("ground truth"), lirf::Error);
  }
  CHECK(env.success());
  CHECK(env.base().calls() == 3);
}

TEST_CASE("check_success_rate reports the measured rate against the requirement") {
  lirf::Rng rng(3);
  MiniDoor env;
  auto push_only = lirf::testing::ConstantPolicy<Vec<3>, Vec<2>>{Vec<2>(1, 0)};
  auto expert = lirf::testing::scripted<Vec<3>, Vec<2>>([&](const Vec<3>&, lirf::Rng&) { return env.expert_action(); });
  const auto fail = lirf::testing::check_success_rate(env, push_only, 20, 0.5, rng);
  const auto pass = lirf::testing::check_success_rate(env, expert, 20, 0.9, rng);
  CHECK_FALSE(fail.passed);
  CHECK(fail.rate == 0.0);
  CHECK(contains(fail.message, "success rate 0 over 20 episodes (required >= 0.5)"));
  CHECK(pass.passed);
  CHECK(pass.rate == 1.0);
}
