// Unit tests of include/lirf/reward/task_reward.hpp (Eq. 2, Verify-aware training)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"
#include "support/allocation_counter.hpp"

using namespace reward_test;

TEST_CASE("LIRF pays D for t below T and D plus lambda D of o star at T") {
  lirf::Rng rng(1);
  MiniDoor env;
  SliderD d;
  auto probe = pull(0.7f);
  lirf::TaskRewardConfig cfg;
  lirf::TaskReward<SliderD, PullProbe> reward(d, probe, cfg, rng.split());
  const Scalar shut = lirf::sigmoid(1.0f);
  for (double theta : {0.0, 90 * deg}) {
    env.restore(MiniDoor::State(0, theta));
    const lirf::Step<Vec<3>> s{env.observe(), 0, false};
    CHECK(reward.reward(env, s, 3, false) == shut);          // dense term only
    CHECK(env.state()[0] == 0.0);                            // no probing before T
    const Scalar r = reward.reward(env, s, MiniDoor::horizon, true);
    // Locked: the pull leaves it shut (D* = D(shut)); unlocked: 3 pulls open it to 0.9.
    const Scalar d_star = theta == 0.0 ? shut : lirf::sigmoid(10 * (0.1f - 0.9f));
    CHECK(r == doctest::Approx(shut + 1000 * d_star));
    CHECK(reward.stats().last_d_star == doctest::Approx(d_star));
  }
  CHECK(reward.stats().episodes == 2);
  lirf::TaskRewardConfig none;
  none.lambda = 0;
  lirf::TaskReward<SliderD, PullProbe> dense(d, probe, none, rng.split());
  env.restore(MiniDoor::State(0, 0));
  CHECK(dense.reward(env, {env.observe(), 0, false}, 8, true) == shut);
}

TEST_CASE("Eq. 2 without its dense term pays lambda D of o star at T alone") {
  lirf::Rng rng(1);
  MiniDoor env;
  SliderD d;
  auto probe = pull(0.7f);
  lirf::TaskRewardConfig cfg;
  cfg.dense = 0;
  lirf::TaskReward<SliderD, PullProbe> reward(d, probe, cfg, rng.split());
  const Scalar shut = lirf::sigmoid(1.0f);
  env.restore(MiniDoor::State(0, 0));
  const lirf::Step<Vec<3>> s{env.observe(), 0, false};
  CHECK(reward.reward(env, s, 3, false) == 0);
  CHECK(reward.reward(env, s, MiniDoor::horizon, true) == doctest::Approx(1000 * shut));
  // A half weight halves the dense term and leaves the terminal one as it is.
  cfg.dense = 0.5;
  lirf::TaskReward<SliderD, PullProbe> half(d, probe, cfg, rng.split());
  env.restore(MiniDoor::State(0, 0));
  CHECK(half.reward(env, s, 3, false) == doctest::Approx(0.5f * shut));
  for (double bad : {-1.0, std::nan("")}) {
    cfg.dense = bad;
    CHECK_THROWS_WITH_AS(cfg.validate(), doctest::Contains("dense must be finite and >= 0"), lirf::Error);
  }
}

TEST_CASE("Verify-aware training re-performs from the world the probe left after a failed verdict") {
  const SliderD d;
  auto probe = pull(0.7f);
  lirf::Rng rng(4);
  SUBCASE("a lock on the second attempt ends the streak") {
    // Start at 80-100 degrees: one turn leaves 50-70 (the pull opens the door: D* low), the
    // re-perform turns it to 20-40 and locks (D* = D(shut) > 0.5), then a fresh reset.
    CountingDoor env;
    ScriptedLearner pi_t;
    lirf::TaskRewardConfig cfg;
    cfg.retries = 9;
    const auto stats = lirf::train_lirf(env, pi_t, d, probe, cfg, 8 * MiniDoor::horizon, rng);
    CHECK(stats.episodes == 8);
    CHECK(stats.retried == 4);
    CHECK(env.resets == 4 + 1);  // the loop begins a ninth episode after the last step
    REQUIRE(pi_t.starts.size() == 8);
    for (std::size_t e = 1; e < 8; e += 2) {
      // Three pulls of 0.3 opened the slider to 0.9; the latch is where the first attempt left it.
      CHECK(pi_t.starts[e][0] == doctest::Approx(0.9));
      CHECK(pi_t.starts[e - 1][0] >= 0.5f);
    }
  }
  SUBCASE("never more than `retries` re-performs in a row") {
    CountingDoor env;
    ScriptedLearner idle;
    idle.turn = 0;  // never locks
    lirf::TaskRewardConfig cfg;
    cfg.retries = 2;
    const auto stats = lirf::train_lirf(env, idle, d, probe, cfg, 9 * MiniDoor::horizon, rng);
    CHECK(stats.retried == 6);  // reset, again, again; three times
    CHECK(env.resets == 3 + 1);
  }
  SUBCASE("retries = 0 is Alg. 1: every episode from reset") {
    CountingDoor env;
    ScriptedLearner idle;
    idle.turn = 0;
    const auto stats = lirf::train_lirf(env, idle, d, probe, {}, 5 * MiniDoor::horizon, rng);
    CHECK(stats.retried == 0);
    CHECK(env.resets == 5 + 1);
  }
  SUBCASE("bad settings name the field") {
    lirf::TaskRewardConfig bad;
    bad.retries = -1;
    CHECK(contains(error_text([&] { bad.validate(); }), "retries"));
    bad.retries = 1;
    bad.judge.threshold = 1;
    CHECK(contains(error_text([&] { bad.validate(); }), "threshold"));
  }
}

TEST_CASE("IRF and LIRF rewards do not allocate once sized") {
  lirf::Rng rng(5);
  World env;
  TinyProbe pi_r(tiny_sac(), rng);
  SliderD d;
  lirf::TaskReward<SliderD, TinyProbe> lirf_reward(d, pi_r, {}, rng.split());
  lirf::IrfPomdp<World> irf(env, {MiniDoor::State(0, 0)}, {MiniDoor::State(0, 90 * deg)});
  lirf::IrfReward<SliderD> irf_reward(d);
  auto run = [&] {
    env.reset(rng);
    auto s = env.step(Vec<2>(0.5f, 0.f));
    lirf_reward.reward(env, s, 1, false);
    lirf_reward.reward(env, s, 8, true);
    auto o = irf.reset(rng);
    for (int t = 1; t <= 3; ++t) {
      const auto ps = irf.step(pi_r.act(o, rng, false));
      irf_reward.reward(irf, ps, t, ps.terminal);
      o = ps.observation;
    }
  };
  run();
  const long before = heap_allocations();
  for (int i = 0; i < 10; ++i) run();
  CHECK(heap_allocations() - before == 0);
}
