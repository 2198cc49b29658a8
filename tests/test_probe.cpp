// Unit tests of include/lirf/reward/probe.hpp (run_probe, Judge, probe_verdict)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

// Pulls the slider open on its first step and pushes it shut again on the second: o* alone
// looks like a locked door whatever the latch.
struct PullThenShut {
  using Observation = Vec<1>;
  using Action = Vec<1>;
  int t = 0;
  void begin_episode() { t = 0; }
  Action act(const Observation&, lirf::Rng&, bool) {
    const int now = t++;
    return Action(now == 0 ? 0.7f : now == 1 ? -1.0f : 0.0f);
  }
};

TEST_CASE("the least verdict sees a door the probe opened and shut again") {
  lirf::Rng rng(2);
  MiniDoor env;
  SliderD d;
  PullThenShut probe;
  const Scalar shut = lirf::sigmoid(1.0f), opened = lirf::sigmoid(10 * (0.1f - 0.3f));
  for (double theta : {0.0, 90 * deg}) {
    CAPTURE(theta);
    env.restore(MiniDoor::State(0, theta));
    CHECK(lirf::probe_verdict(env, probe, d, rng) == shut);  // final frame: shut again either way
    CHECK(env.state()[0] == 0.0);
    env.restore(MiniDoor::State(0, theta));
    const Scalar least = lirf::probe_verdict(env, probe, d, rng, lirf::Judge{lirf::IrfVerdict::least});
    CHECK(least == (theta == 0.0 ? shut : opened));  // a locked slider never moved
  }
  // The same choice reaches Eq. 2, Verify, the IRF figures and the threshold calibration.
  lirf::TaskRewardConfig cfg;
  cfg.judge.verdict = lirf::IrfVerdict::least;
  lirf::TaskReward<SliderD, PullThenShut> reward(d, probe, cfg, rng.split());
  env.restore(MiniDoor::State(0, 90 * deg));
  CHECK(reward.reward(env, {env.observe(), 0, false}, MiniDoor::horizon, true) ==
        doctest::Approx(shut + 1000 * opened));
  std::vector<MiniDoor::State> examples = {MiniDoor::State(0, 0), MiniDoor::State(0, 90 * deg)};
  CHECK(lirf::evaluate_irf(env, probe, d, examples, rng).accuracy == 0.5);
  CHECK(lirf::evaluate_irf(env, probe, d, examples, rng, lirf::Judge{lirf::IrfVerdict::least}).accuracy == 1.0);
  const auto tau = lirf::calibrate_threshold(env, probe, d, {examples[0]}, {examples[1]}, rng,
                                             lirf::Judge{lirf::IrfVerdict::least});
  CHECK(tau.balanced_accuracy() == 1.0);
  lirf::VerifyConfig vc;
  vc.judge.verdict = lirf::IrfVerdict::least;
  vc.max_iterations = 3;
  TurnOncePolicy pi_t;
  env.restore(MiniDoor::State(0, 90 * deg));
  const auto r = lirf::perform_and_verify(env, pi_t, probe, d, rng, vc);
  CHECK(r.claimed_success);  // 90 -> 60 (seen open: go on) -> 30 (locked)
  CHECK(r.iterations == 2);
  // A verdict that is not one of the two is refused wherever it is configured.
  const auto bad = static_cast<lirf::IrfVerdict>(5);
  CHECK_THROWS_WITH_AS(lirf::probe_verdict(env, probe, d, rng, lirf::Judge{bad}), doctest::Contains("verdict"), lirf::Error);
  lirf::TaskRewardConfig bad_lirf;
  bad_lirf.judge.verdict = bad;
  CHECK_THROWS_WITH_AS(bad_lirf.validate(), doctest::Contains("TaskRewardConfig"), lirf::Error);
  lirf::VerifyConfig bad_verify;
  bad_verify.judge.verdict = bad;
  CHECK_THROWS_WITH_AS(bad_verify.validate(), doctest::Contains("VerifyConfig"), lirf::Error);
}
