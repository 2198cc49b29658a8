// Unit tests of include/lirf/reward/irf.hpp (the IRF POMDP, Eq. 1, evaluate_irf)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("Eq 1 pays log D for sigma in P and log of one minus D for sigma in N") {
  lirf::Rng rng(1);
  MiniDoor world;
  const std::vector<MiniDoor::State> p{MiniDoor::State(0, 0)};
  // N is a label of origin: the second negative is in fact locked and is still paid as N.
  const std::vector<MiniDoor::State> n{MiniDoor::State(0, 90 * deg), MiniDoor::State(0, 0)};
  lirf::IrfPomdp<MiniDoor> irf(world, p, n);
  SliderD d;
  lirf::IrfReward<SliderD> reward(d);
  auto probe = pull(0.7f);
  const double shut_logit = 1.0, open_logit = 10 * (0.1 - 0.3);
  double seen_locked_negative = 0;
  for (int e = 0; e < 6; ++e) {
    auto o = irf.reset(rng);
    CHECK(irf.positive() == (e % 2 == 0));
    const bool locked = world.locked();
    for (int t = 1; t <= MiniDoor::Probe::horizon; ++t) {
      const auto s = irf.step(probe.act(o, rng, true));
      CHECK(s.terminal == (t == MiniDoor::Probe::horizon));
      const Scalar r = reward.reward(irf, s, t, s.terminal);
      CHECK(r == lirf::irf_reward(d, lirf::frame(world), irf.positive()));
      if (irf.positive()) {
        CHECK(r == doctest::Approx(-std::log1p(std::exp(-shut_logit))));  // log sigmoid(1)
      } else if (locked) {
        seen_locked_negative += 1;
        CHECK(r == doctest::Approx(-std::log1p(std::exp(shut_logit))));  // log(1 - sigmoid(1))
      } else if (t == 1) {
        CHECK(r == doctest::Approx(-std::log1p(std::exp(open_logit))));  // opened to p = 0.3
      }
      o = s.observation;
    }
  }
  CHECK(seen_locked_negative > 0);
  CHECK(irf.report().episodes == 6);
  CHECK(irf.report().positive_episodes == 3);
}

TEST_CASE("destroyed positives are replaced and counted only by the ground-truth keeper") {
  lirf::Rng rng(2);
  GuardedWorld world;
  const auto p = lirf::draw_positives(world, 4, rng);
  const std::vector<MiniDoor::State> n{MiniDoor::State(0, 90 * deg)};
  auto yank = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(1.0f)};
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  auto run = [&](auto& probe, auto keeper) {
    lirf::IrfPomdp<GuardedWorld, decltype(keeper)> irf(world, p, n, keeper);
    for (int e = 0; e < 10; ++e) {
      auto o = irf.reset(rng);
      for (int t = 0; t < 3; ++t) o = irf.step(probe.act(o, rng, true)).observation;
    }
    irf.settle(rng);
    return std::make_pair(irf.report(), irf.positives());
  };
  // Three yanks always rattle a centred latch loose: every positive episode destroys one.
  const auto [yanked, p_after] = run(yank, lirf::ReplaceDestroyedExamples{});
  CHECK(yanked.positive_episodes == 5);
  CHECK(yanked.positives_replaced == 5);
  for (const auto& s : p_after) {
    world.restore(s);
    CHECK(world.success());  // replaced by fresh examples
  }
  const auto [gentled, unused] = run(gentle, lirf::ReplaceDestroyedExamples{});
  CHECK(gentled.positives_replaced == 0);
  // The default keeper never reads ground truth, even when the probe destroys everything.
  lirf::testing::ArmedScope armed(world.base());
  const auto [restored, same] = run(yank, lirf::RestoreExamples{});
  CHECK(restored.positives_replaced == 0);
  CHECK(same.size() == p.size());
  CHECK_THROWS_AS(run(yank, lirf::ReplaceDestroyedExamples{}), lirf::Error);
}

TEST_CASE("evaluate_irf scores pulling against passive judging on aliased examples") {
  lirf::Rng rng(3);
  World world;
  std::vector<MiniDoor::State> examples;
  for (int i = 0; i < 10; ++i) {
    examples.push_back(world.sample_success(rng));
    examples.push_back(MiniDoor::State(0, rng.uniform(80, 100) * deg));  // aliased failures
  }
  SliderD d;
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  auto yank = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(1.0f)};
  const auto passive = lirf::evaluate_single_frame(world, d, examples);
  const auto pulled = lirf::evaluate_irf(world, gentle, d, examples, rng);
  const auto yanked = lirf::evaluate_irf(world, yank, d, examples, rng);
  CHECK(passive.accuracy == 0.5);
  CHECK(pulled.accuracy == 1.0);
  CHECK(pulled.positives == 10);
  CHECK(pulled.positives_destroyed == 0);
  CHECK(yanked.positives_destroyed == 10);
  CHECK(yanked.positive_accuracy == 0.0);
}
