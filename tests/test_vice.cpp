// Unit tests of include/lirf/reward/vice.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"
#include "support/allocation_counter.hpp"

using namespace reward_test;

TEST_CASE("Vice pays the selected reward and trains on the policy frames") {
  lirf::Rng rng(2);
  World env;
  lirf::ViceConfig cfg;
  cfg.classifier.batch_size = 8;
  cfg.train_every = 3;
  cfg.train_steps = 2;
  for (auto kind : {lirf::ViceRewardKind::logit, lirf::ViceRewardKind::log_probability,
                    lirf::ViceRewardKind::probability}) {
    cfg.reward = kind;
    TinyVice vice(cfg, rng);
    vice.add_positives(env, lirf::draw_positives(env, 5, rng));
    CHECK(vice.classifier().positives().size() == 5);
    env.reset(rng);
    const auto s = env.step(Vec<2>(0.3f, 0.1f));
    const Vec<3> f = lirf::frame(env);
    const Scalar logit = vice.classifier().logit(f);
    const Scalar r = vice.reward(env, s, 1, false);
    const Scalar expected = kind == lirf::ViceRewardKind::logit             ? logit
                            : kind == lirf::ViceRewardKind::log_probability ? lirf::log_sigmoid(logit)
                                                                            : lirf::sigmoid(logit);
    CHECK(r == expected);
    CHECK(vice.classifier().negatives().size() == 1);
    vice.reward(env, s, 2, false);
    CHECK(vice.classifier().stats().updates == 0);
    vice.reward(env, s, 3, false);  // every third step: two classifier updates
    CHECK(vice.classifier().stats().updates == 2);
  }
}

TEST_CASE("VICE reward and classifier updates do not allocate once sized") {
  lirf::Rng rng(4);
  World env;
  lirf::ViceConfig cfg;
  cfg.classifier.batch_size = 32;
  cfg.train_every = 1;
  TinyVice vice(cfg, rng);
  vice.add_positives(env, lirf::draw_positives(env, 10, rng));
  env.reset(rng);
  auto s = env.step(Vec<2>(0.5f, 0.2f));
  vice.reward(env, s, 1, false);  // sizes the network caches
  const long before = heap_allocations();
  for (int t = 2; t < 30; ++t) {
    s = env.step(Vec<2>(0.1f, -0.3f));
    vice.reward(env, s, t, false);
  }
  CHECK(heap_allocations() - before == 0);
  CHECK(vice.classifier().stats().updates == 29);
}
