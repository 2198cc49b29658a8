// Unit tests of include/lirf/reward/gaifo.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("GAIfO judges frame pairs of the expert against the policy") {
  lirf::Rng rng(3);
  World env;
  lirf::GaifoConfig cfg;
  cfg.discriminator.batch_size = 16;
  cfg.train_every = 2;
  lirf::Gaifo<lirf::Mlp<6, 16, 16, 1>> gaifo(cfg, rng);
  CHECK_THROWS_AS(lirf::train_gaifo(env, *std::make_unique<TinyTask>(tiny_sac(), rng), gaifo, 10, rng), lirf::Error);
  // A scripted expert that reads the world; its demonstrations lock the door.
  auto expert = [](const World& w, lirf::Rng&) { return w.base().expert_action(); };
  gaifo.collect_demonstrations(env, expert, 3, rng);
  CHECK(gaifo.demonstrations() == 3);
  CHECK(gaifo.discriminator().positives().size() == 3 * World::horizon);
  CHECK(env.base().success());
  // The reward sees (o, o') through FramePairs.
  lirf::FramePairs<World> pairs(env);
  pairs.reset(rng);
  const Vec<3> before = lirf::frame(env);
  const auto s = pairs.step(Vec<2>(0.5f, 0.5f));
  CHECK(pairs.previous_frame() == before);
  const Scalar r = gaifo.reward(pairs, s, 1, false);
  CHECK(r == gaifo.discriminator().log_probability(decltype(gaifo)::pair(before, lirf::frame(env))));
  CHECK(gaifo.discriminator().negatives().size() == 1);
  TinyTask agent(tiny_sac(), rng);
  lirf::train_gaifo(env, agent, gaifo, 100, rng);
  CHECK(gaifo.discriminator().negatives().size() == 101);
  CHECK(gaifo.discriminator().stats().updates == 50);
}
