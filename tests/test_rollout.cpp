// Unit tests of include/lirf/rl/rollout.hpp: one episode of a policy, nothing learning.
#include <doctest/doctest.h>

#include <vector>

#include "lirf/rl/rollout.hpp"
#include "lirf/testing.hpp"
#include "support/allocation_counter.hpp"

using lirf::Scalar;
using lirf::Vec;
using lirf::testing::MiniDoor;

namespace {

// A world that pays 1 a step, ends for good after `terminal_at` steps, and counts its resets.
struct Counter {
  using Observation = Vec<1>;
  using Action = Vec<1>;
  static constexpr int horizon = 5;
  int terminal_at = 100, t = 0, resets = 0, resumes = 0;
  Observation reset(lirf::Rng&) {
    ++resets;
    t = 0;
    return observe();
  }
  Observation resume(lirf::Rng&) {
    ++resumes;
    return observe();
  }
  lirf::Step<Observation> step(const Action&) {
    ++t;
    return {observe(), 1, t >= terminal_at};
  }
  Observation observe() const { return Observation(static_cast<Scalar>(t)); }
};
static_assert(lirf::Environment<Counter>);

// Records what it was asked and in which order.
struct Recorder {
  using Observation = Vec<1>;
  using Action = Vec<1>;
  std::vector<int> log;  // -1: begin_episode; otherwise the observation acted on
  std::vector<bool> modes;
  void begin_episode() { log.push_back(-1); }
  Action act(const Observation& o, lirf::Rng&, bool deterministic) {
    log.push_back(static_cast<int>(o[0]));
    modes.push_back(deterministic);
    return Action::Zero();
  }
};

}  // namespace

TEST_CASE("rollout begins with the policy's hook then reset and steps to the horizon") {
  Counter env;
  Recorder policy;
  lirf::Rng rng(1);
  std::vector<int> seen;
  int ends = 0;
  const auto r = lirf::rollout(
      env, policy, rng, {}, [&](const lirf::RolloutStep<Counter>& s) { seen.push_back(s.t); },
      [&](const Counter& world, const lirf::RolloutResult& end) {
        ++ends;
        CHECK(world.t == end.steps);
      });
  CHECK(r.steps == Counter::horizon);
  CHECK(r.ret == Counter::horizon);
  CHECK_FALSE(r.terminal);
  CHECK(env.resets == 1);
  CHECK(ends == 1);
  CHECK(seen == std::vector<int>{0, 1, 2, 3, 4, 5});
  CHECK(policy.log == std::vector<int>{-1, 0, 1, 2, 3, 4});
  CHECK(policy.modes == std::vector<bool>(5, true));  // the mode by default
}

TEST_CASE("rollout stops at a terminal step and resume starts from the world as it is") {
  Counter env;
  env.terminal_at = 2;
  Recorder policy;
  lirf::Rng rng(1);
  auto r = lirf::rollout(env, policy, rng);
  CHECK(r.steps == 2);
  CHECK(r.terminal);
  lirf::RolloutOptions again;
  again.start = lirf::EpisodeStart::resume;
  again.deterministic = false;
  env.terminal_at = 4;
  r = lirf::rollout(env, policy, rng, again);
  CHECK(env.resets == 1);
  CHECK(env.resumes == 1);
  CHECK(r.steps == 2);  // steps 3 and 4 of the world's count
  CHECK(policy.log == std::vector<int>{-1, 0, 1, -1, 2, 3});
  CHECK(policy.modes.back() == false);
}

TEST_CASE("rollout does not allocate") {
  MiniDoor env;
  lirf::testing::ConstantPolicy<Vec<3>, Vec<2>> push{Vec<2>(1, 0)};
  lirf::Rng rng(3);
  lirf::rollout(env, push, rng);
  const long before = heap_allocations();
  Scalar last = 0;
  for (int k = 0; k < 10; ++k)
    lirf::rollout(env, push, rng, {}, [&](const lirf::RolloutStep<MiniDoor>& s) { last = s.observation[0]; });
  CHECK(heap_allocations() == before);
  CHECK(last == doctest::Approx(0));
}
