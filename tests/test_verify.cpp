// Unit tests of include/lirf/reward/verify.hpp (Alg. 2)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("verify stops once D of o star exceeds one half and keeps the world between rounds") {
  lirf::Rng rng(1);
  MiniDoor env;
  env.restore(MiniDoor::State(1, 90 * deg));
  TurnOncePolicy pi_t;
  auto pi_r = pull(0.7f);
  SliderD d;
  std::vector<Scalar> seen;
  const auto r = lirf::perform_and_verify(env, pi_t, pi_r, d, rng, {},
                                          [&](const lirf::VerifyIteration& it) { seen.push_back(it.d_star); });
  // 90 -> 60 (unlocked: the pull opens it, D* low) -> 30 (locked: D* = D(shut)).
  CHECK(r.claimed_success);
  CHECK(r.iterations == 2);
  REQUIRE(seen.size() == 2);
  CHECK(seen[0] < 0.5f);
  CHECK(seen[1] == lirf::sigmoid(1.0f));
  CHECK(r.d_star == seen[1]);
  CHECK(pi_t.episodes == 2);
  CHECK(env.success());
}

TEST_CASE("verify gives up after ten iterations") {
  lirf::Rng rng(1);
  MiniDoor env;
  env.restore(MiniDoor::State(1, 90 * deg));
  auto idle = lirf::testing::ConstantPolicy<Vec<3>, Vec<2>>{};
  auto pi_r = pull(0.7f);
  SliderD d;
  const auto r = lirf::perform_and_verify(env, idle, pi_r, d, rng);
  CHECK_FALSE(r.claimed_success);
  CHECK(r.iterations == 10);
  lirf::VerifyConfig three;
  three.max_iterations = 3;
  lirf::Verifier verifier(idle, pi_r, d, three);
  CHECK(verifier.run(env, rng).iterations == 3);
}

TEST_CASE("evaluate_verify reports ground truth success against the iteration budget") {
  lirf::Rng rng(2);
  MiniDoor env;
  TurnOncePolicy pi_t;
  auto pi_r = pull(0.7f);
  SliderD d;
  const auto ev = lirf::evaluate_verify(env, pi_t, pi_r, d, 40, rng);
  // From 90 +- 10: one turn leaves it unlocked, the second locks it (unless it stops at 40).
  CHECK(ev.success_by_budget.size() == 10);
  CHECK(ev.success_by_budget[0] == 0.0);
  CHECK(ev.success_by_budget[1] >= 0.9);
  CHECK(ev.success_rate >= 0.9);
  CHECK(ev.false_claim_rate == 0.0);
  CHECK(ev.mean_iterations >= 2.0);
  int total = 0;
  for (int h : ev.iterations_histogram) total += h;
  CHECK(total == 40);
  CHECK(ev.iterations_histogram[0] == 0);
}
