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
  // A gentle pull neither locks a door nor unlocks one.
  CHECK(ev.probe_completed_rate == 0.0);
  CHECK(ev.probe_undid_rate == 0.0);
}

// Turns the latch 60 degrees and pushes the door a little: the latch ends in the lock window
// (90 +- 10 -> 30 +- 10) with the door still open, so the task is not done.
struct TurnTwiceNoShut {
  using Observation = Vec<3>;
  using Action = Vec<2>;
  int t = 0;
  void begin_episode() { t = 0; }
  Action act(const Observation&, lirf::Rng&, bool) {
    const int k = t++;
    return Action(k == 0 ? 0.2f : 0.0f, k < 2 ? -1.0f : 0.0f);
  }
};

TEST_CASE("evaluate_verify counts the episodes whose probe finished the task or undid it") {
  SUBCASE("a probe that pushes the door shut locks doors the task robot left open") {
    lirf::Rng rng(3);
    MiniDoor env;
    TurnTwiceNoShut pi_t;
    auto push = pull(-1.0f);
    SliderD d;
    const auto ev = lirf::evaluate_verify(env, pi_t, push, d, 40, rng);
    CHECK(ev.success_by_budget[0] >= 0.9);  // read after the first verification
    CHECK(ev.probe_completed_rate >= 0.9);
    CHECK(ev.probe_completed_rate <= ev.success_rate);
    CHECK(ev.probe_undid_rate == 0.0);
  }
  SUBCASE("a yank rattles the latch of a door the task robot locked") {
    lirf::Rng rng(3);
    MiniDoor env;
    TurnOncePolicy pi_t;
    auto yank = pull(1.0f);
    SliderD d;
    const auto ev = lirf::evaluate_verify(env, pi_t, yank, d, 40, rng);
    // The second perform locks the door (latch 30 +- 10); the yank turns it 15 degrees further
    // out, past the 40-degree window unless it started below 25, and the pull opens it.
    CHECK(ev.probe_undid_rate >= 0.5);
    CHECK(ev.probe_completed_rate == 0.0);
  }
}
