// Unit tests of include/lirf/reward/gt_reward.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("the GT state reward pays for success only") {
  MiniDoor env;
  lirf::GroundTruthReward every;
  lirf::GroundTruthReward at_end{lirf::GroundTruthReward::When::last_step};
  env.restore(MiniDoor::State(0, 0));
  const lirf::Step<Vec<3>> s{env.observe(), 0, false};
  CHECK(every.reward(env, s, 1, false) == 1);
  CHECK(at_end.reward(env, s, 1, false) == 0);
  CHECK(at_end.reward(env, s, 8, true) == 1);
  env.restore(MiniDoor::State(0, 90 * deg));
  CHECK(every.reward(env, s, 1, false) == 0);
}
