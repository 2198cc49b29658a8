// Unit tests of include/lirf/reward/negatives.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("negatives are the final states of task rollouts") {
  lirf::Rng rng(6);
  World env;
  auto still = lirf::testing::scripted<Vec<12>, Vec<2>>([](const Vec<12>&, lirf::Rng&) { return Vec<2>(1, 0); });
  const auto n = lirf::collect_negatives(env, still, 5, rng);
  REQUIRE(n.size() == 5);
  for (const auto& s : n) {
    CHECK(s[0] == 0.0);                       // pushed shut
    CHECK(std::abs(s[1] - 90 * deg) <= 10 * deg + 1e-9);  // latch untouched: unlocked
  }
  CHECK_THROWS_AS(lirf::collect_negatives(env, still, 0, rng), lirf::Error);
}

// A policy that pushes the door shut when asked for its mode and does nothing when sampled.
struct ModeCloses {
  using Observation = Vec<12>;
  using Action = Vec<2>;
  Action act(const Observation&, lirf::Rng&, bool deterministic) const {
    return deterministic ? Action(1, 0) : Action(0, 0);
  }
};

TEST_CASE("negatives from sampled mode and mixed rollouts") {
  lirf::Rng rng(6);
  World env;
  ModeCloses policy;
  auto closed = [](const MiniDoor::State& s) { return s[0] == 0.0; };
  for (const auto& s : lirf::collect_negatives(env, policy, 4, rng, lirf::NegativeRollouts::sampled)) CHECK_FALSE(closed(s));
  for (const auto& s : lirf::collect_negatives(env, policy, 4, rng, lirf::NegativeRollouts::mode)) CHECK(closed(s));
  const auto mixed = lirf::collect_negatives(env, policy, 6, rng, lirf::NegativeRollouts::mixed);
  REQUIRE(mixed.size() == 6);
  for (std::size_t i = 0; i < mixed.size(); ++i) CHECK(closed(mixed[i]) == (i % 2 == 1));  // sampled, mode, ...
  CHECK_THROWS_WITH_AS(lirf::collect_negatives(env, policy, 2, rng, static_cast<lirf::NegativeRollouts>(7)),
                       doctest::Contains("NegativeRollouts"), lirf::Error);
}
