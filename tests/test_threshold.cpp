// Unit tests of include/lirf/reward/threshold.hpp
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

TEST_CASE("best threshold separates the scores at the middle of the widest gap") {
  const auto c = lirf::best_threshold({0.45f, 0.55f, 0.6f}, {0.01f, 0.02f, 0.4f});
  CHECK(c.threshold == doctest::Approx(0.425));
  CHECK(c.positive_rate == 1.0);
  CHECK(c.negative_rate == 1.0);
  // Two thresholds tie at 0.75: the upper of the two is taken.
  const auto t = lirf::best_threshold({0.3f, 0.8f}, {0.1f, 0.5f});
  CHECK(t.threshold == doctest::Approx(0.65));
  CHECK(t.balanced_accuracy() == 0.75);
  // Saturated scores: the threshold stays below 1, as VerifyConfig requires.
  const auto top = lirf::best_threshold({1.0f, 1.0f}, {0.2f});
  CHECK(top.threshold == doctest::Approx(0.6));
  CHECK_NOTHROW(lirf::VerifyConfig{10, lirf::Judge{.threshold = top.threshold}, true}.validate());
}

TEST_CASE("best threshold is never beaten by any other threshold on overlapping scores") {
  lirf::Rng rng(5);
  std::vector<Scalar> pos, neg;
  for (int i = 0; i < 60; ++i) pos.push_back(static_cast<Scalar>(rng.uniform(0.3, 0.9)));
  for (int i = 0; i < 90; ++i) neg.push_back(static_cast<Scalar>(rng.uniform(0.0, 0.5)));
  const auto c = lirf::best_threshold(pos, neg);
  auto balanced = [&](Scalar t) {
    double tp = 0, tn = 0;
    for (Scalar p : pos) tp += p > t;
    for (Scalar n : neg) tn += n <= t;
    return 0.5 * (tp / pos.size() + tn / neg.size());
  };
  CHECK(c.balanced_accuracy() == doctest::Approx(balanced(c.threshold)));
  CHECK(c.balanced_accuracy() > 0.8);
  double best_on_grid = 0;
  for (int k = 0; k < 1000; ++k) best_on_grid = std::max(best_on_grid, balanced(static_cast<Scalar>(k) / 1000));
  CHECK(best_on_grid <= c.balanced_accuracy() + 1e-12);
}

TEST_CASE("best threshold rejects empty sets and scores outside zero to one") {
  CHECK(contains(error_text([] { lirf::best_threshold({}, {0.1f}); }), "need at least one positive score"));
  CHECK(contains(error_text([] { lirf::best_threshold({0.9f}, {}); }), "need at least one negative score"));
  CHECK(contains(error_text([] { lirf::best_threshold({1.5f}, {0.1f}); }), "positive scores must be in [0, 1]"));
  CHECK(contains(error_text([] { lirf::best_threshold({0.9f}, {std::nanf("")}); }), "negative scores must be in [0, 1]"));
}

TEST_CASE("a calibrated threshold keeps the successes a shy D puts under one half") {
  ShyD d;
  lirf::Rng rng(4);
  GuardedWorld world;
  const auto [p, n] = shut_doors(world, rng);
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  lirf::JudgeCalibration c;
  {
    lirf::testing::ArmedScope armed(world.base());  // calibration reads no ground truth
    c = lirf::calibrate_threshold(world, gentle, d, p, n, rng);
  }
  CHECK(world.base().calls() == 0);
  CHECK(c.judge.threshold < 0.45f);
  CHECK(c.judge.threshold > 0.1f);
  CHECK(c.positive_rate == 1.0);
  CHECK(c.negative_rate == 1.0);
  std::vector<MiniDoor::State> examples = p;
  examples.insert(examples.end(), n.begin(), n.end());
  CHECK(lirf::evaluate_irf(world, gentle, d, examples, rng).positive_accuracy == 0.0);
  CHECK(lirf::evaluate_irf(world, gentle, d, examples, rng, c.judge).accuracy == 1.0);
  // Verify with it stops on the first success instead of running out of iterations.
  MiniDoor env;
  TurnOncePolicy pi_t;
  auto pull_once = pull(0.7f);
  env.restore(MiniDoor::State(1, 90 * deg));
  CHECK(lirf::perform_and_verify(env, pi_t, pull_once, d, rng).iterations == 10);
  env.restore(MiniDoor::State(1, 90 * deg));
  const auto r = lirf::perform_and_verify(env, pi_t, pull_once, d, rng, lirf::VerifyConfig{10, c.judge, true});
  CHECK(r.claimed_success);
  CHECK(r.iterations == 2);
  CHECK(env.success());
  CHECK(contains(error_text([&] { lirf::calibrate_threshold(world, gentle, d, {}, n, rng); }),
                 "need at least one positive example"));
}
