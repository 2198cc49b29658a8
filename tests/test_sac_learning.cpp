// SAC learning a task end to end: minutes under the sanitizers, so labelled `learning` and run in
// Release only, like the pipelines' learning tests (the update it exercises is unit-tested in
// test_sac.cpp in every build).
#include <doctest/doctest.h>

#include <cstdint>

#include "lirf/envs/pendulum.hpp"
#include "lirf/rl/evaluate.hpp"
#include "lirf/rl/loop.hpp"
#include "support/small_sac.hpp"

using lirf_test::SmallSac;
using lirf_test::small_config;

TEST_CASE("SAC learns Pendulum to a mean return above -400 over three seeds") {
  // Three seeds, not one: the float path (SIMD width) decides where a single run ends.
  double sum = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    lirf::Rng rng(seed);
    lirf::Pendulum env;
    SmallSac sac(small_config(), rng);
    lirf::EnvReward reward;
    lirf::train(env, sac, reward, 10000, rng);
    lirf::Rng eval_rng(1000);
    const auto ev = lirf::evaluate(env, sac, 10, eval_rng);
    MESSAGE("Pendulum, seed " << seed << ", mean return after 10000 steps: " << ev.mean_return);
    sum += ev.mean_return;
  }
  CHECK(sum / 3 >= -400);
}
