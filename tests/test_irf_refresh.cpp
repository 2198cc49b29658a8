// Unit tests of include/lirf/reward/irf_refresh.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("a re-perform after a refresh round starts from the world the probe left") {
  // The refresh trains pi_R on restored examples, which moves the world; the re-perform must
  // start from the probe's outcome all the same. The reference pays the same verdict without
  // refreshing, through a copy of the same pi_R.
  lirf::Rng rng(6);
  World env;
  TinyProbe pi_r(tiny_sac(), rng);
  TinyProbe same = pi_r;
  const SliderD d;
  const auto p = lirf::draw_positives(env, 4, rng);
  std::vector<MiniDoor::State> n{MiniDoor::State(0, 60 * deg), MiniDoor::State(1, 90 * deg)};
  lirf::IrfRefreshConfig every_episode;
  every_episode.every = 1;
  every_episode.steps = 2 * MiniDoor::Probe::horizon;
  lirf::TaskRewardConfig cfg;
  cfg.retries = 1;
  cfg.judge.threshold = Scalar(0.999);  // whatever this untrained probe does, re-perform
  lirf::RefreshedTaskReward<World, TinyProbe, SliderD> refreshed(
      d, pi_r, cfg, lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, n, every_episode, rng.split()),
      lirf::Rng(11));
  lirf::TaskReward<SliderD, TinyProbe> plain(d, same, cfg, lirf::Rng(11));
  const MiniDoor::State s_T(0, 60 * deg);
  env.restore(s_T);
  const lirf::Step<World::Observation> step{env.observe(), 0, true};
  plain.reward(env, step, MiniDoor::horizon, true);
  const MiniDoor::State after_probe = env.state();
  env.restore(s_T);
  refreshed.reward(env, step, MiniDoor::horizon, true);
  CHECK(refreshed.refresh().stats().refreshes == 1);
  CHECK(refreshed.stats().last_d_star == plain.stats().last_d_star);
  CHECK(env.state() == after_probe);
  CHECK(refreshed.resume_next(env));
  CHECK_FALSE(refreshed.resume_next(env));  // asked once per episode
}

TEST_CASE("IRF refresh keeps the latest outcomes as negatives and trains a copy of pi R on schedule") {
  World env;
  lirf::Rng rng(3);
  TinyProbe pi_r(tiny_sac(), rng);
  const SliderD d;
  const auto p = lirf::draw_positives(env, 4, rng);
  std::vector<MiniDoor::State> n;
  for (int i = 0; i < 3; ++i) {
    env.reset(rng);
    n.push_back(env.state());
  }
  lirf::IrfRefreshConfig cfg;
  cfg.every = 2;
  cfg.steps = 2 * MiniDoor::Probe::horizon;
  cfg.recent = 3;
  lirf::IrfRefresh<World, TinyProbe, SliderD> refresh(pi_r, d, p, n, cfg, rng.split());
  std::vector<MiniDoor::State> outcomes;
  for (int k = 0; k < 5; ++k) {
    env.reset(rng);
    outcomes.push_back(env.state());
    refresh.after_episode(env, outcomes.back());
  }
  CHECK(refresh.stats().outcomes == 5);
  CHECK(refresh.stats().refreshes == 2);         // after outcomes 2 and 4
  CHECK(refresh.stats().probe_episodes == 4);    // two whole probe episodes each
  CHECK(pi_r.steps() == 2 * cfg.steps);
  // The ring holds outcomes 3, 4, 5 (the first two were overwritten in place).
  const std::vector<MiniDoor::State> ring{outcomes[3], outcomes[4], outcomes[2]};
  CHECK(refresh.recent_outcomes() == ring);
  lirf::IrfRefreshConfig bad = cfg;
  bad.steps = 0;
  CHECK(contains(error_text([&] { lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, n, bad, lirf::Rng(1)); }),
                 "steps"));
  CHECK(contains(error_text([&] { lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, {}, cfg, lirf::Rng(1)); }),
                 "negative"));
}

TEST_CASE("IRF refresh can leave the re-performs' outcomes out of its negatives") {
  // Every verdict asks for a re-perform, one in a row at most: episodes alternate between a fresh
  // start and a re-perform. With reperformed_outcomes off only the fresh starts' outcomes count;
  // the re-performs are paid Eq. 2 all the same.
  for (const bool keep : {true, false}) {
    CAPTURE(keep);
    lirf::Rng rng(8);
    World env;
    TinyProbe pi_r(tiny_sac(), rng);
    const SliderD d;
    const auto p = lirf::draw_positives(env, 4, rng);
    std::vector<MiniDoor::State> n{MiniDoor::State(0, 60 * deg)};
    lirf::IrfRefreshConfig rcfg;
    rcfg.every = 100;  // no refresh round: only the ring is watched
    rcfg.recent = 10;
    rcfg.reperformed_outcomes = keep;
    lirf::TaskRewardConfig cfg;
    cfg.retries = 1;
    cfg.judge.threshold = Scalar(0.999);
    lirf::RefreshedTaskReward<World, TinyProbe, SliderD> reward(
        d, pi_r, cfg, lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, n, rcfg, rng.split()), lirf::Rng(2));
    std::vector<MiniDoor::State> fresh_outcomes;
    for (int e = 0; e < 6; ++e) {
      const bool again = reward.resume_next(env);
      CHECK(again == (e % 2 == 1));
      if (!again) env.reset(rng);
      const MiniDoor::State s_T = env.state();
      if (!again) fresh_outcomes.push_back(s_T);
      const lirf::Step<World::Observation> step{env.observe(), 0, true};
      reward.reward(env, step, MiniDoor::horizon, true);
    }
    CHECK(reward.stats().episodes == 6);
    CHECK(reward.stats().retried == 3);
    CHECK(reward.refresh().stats().outcomes == (keep ? 6 : 3));
    if (!keep) CHECK(reward.refresh().recent_outcomes() == fresh_outcomes);
  }
}
