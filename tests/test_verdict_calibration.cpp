// Unit tests of include/lirf/reward/verdict_calibration.hpp: the Platt scaling of D's verdicts,
// and its end-to-end use on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include "support/reward_fixtures.hpp"

using namespace reward_test;

namespace {
double logit(double p) { return std::log(p / (1 - p)); }
Scalar sig(double z) { return static_cast<Scalar>(1 / (1 + std::exp(-z))); }
static_assert(lirf::Classifier<lirf::CalibratedClassifier<ShyD>, Vec<3>>);
}  // namespace

TEST_CASE("Platt scaling on two distinct scores meets the smoothed targets exactly") {
  // Two scores, two parameters: the fit reaches Platt's targets (n+ + 1)/(n+ + 2) and 1/(n- + 2)
  // whatever the classes' sizes, since both classes sit on one score each.
  const std::vector<Scalar> pos(10, sig(1)), neg(1000, sig(-1));
  const lirf::VerdictCalibration c = lirf::fit_verdict_calibration(pos, neg);
  // The scores are floats: their logits are 1 and -1 to float precision.
  const double x_pos = logit(pos[0]), x_neg = logit(neg[0]);
  const double hi = logit(11.0 / 12.0), lo = logit(1.0 / 1002.0);
  CHECK(c.a * x_pos + c.b == doctest::Approx(hi).epsilon(1e-4));
  CHECK(c.a * x_neg + c.b == doctest::Approx(lo).epsilon(1e-4));
  // Symmetric classes: b = 0 and a = logit(t+) / x.
  const lirf::VerdictCalibration s = lirf::fit_verdict_calibration({sig(1), sig(1), sig(1)}, {sig(-1), sig(-1), sig(-1)});
  CHECK(std::abs(s.b) < 1e-4);
  CHECK(s.a * x_pos == doctest::Approx(std::log(4.0)).epsilon(1e-4));
}

TEST_CASE("Platt scaling moves one half to where shy scores separate, and raw_threshold says where") {
  // Every positive scores under 0.5: raw D* > 0.5 claims none of them.
  lirf::Rng rng(11);
  std::vector<Scalar> pos, neg;
  for (int i = 0; i < 80; ++i) pos.push_back(static_cast<Scalar>(rng.uniform(0.30, 0.48)));
  for (int i = 0; i < 120; ++i) neg.push_back(static_cast<Scalar>(rng.uniform(0.01, 0.25)));
  const lirf::VerdictCalibration c = lirf::fit_verdict_calibration(pos, neg);
  CHECK(c.a > 0);
  const double raw = c.raw_threshold();
  CHECK(raw > 0.25);
  CHECK(raw < 0.30);
  auto calibrated = [&](Scalar p) { return sig(c.calibrated_logit(logit(p))); };
  for (Scalar p : pos) CHECK(calibrated(p) > 0.5f);
  for (Scalar n : neg) CHECK(calibrated(n) < 0.5f);
  // The same decision as the raw score against raw_threshold(), on a grid of scores (away from
  // the boundary itself, where float rounding decides).
  for (int k = 1; k < 1000; ++k) {
    const Scalar p = static_cast<Scalar>(k / 1000.0);
    if (std::abs(double(p) - raw) < 1e-4) continue;
    CHECK((calibrated(p) > 0.5f) == (double(p) > raw));
  }
}

TEST_CASE("Platt scaling of overlapping scores is the maximum of the likelihood") {
  lirf::Rng rng(3);
  std::vector<Scalar> pos, neg;
  for (int i = 0; i < 50; ++i) pos.push_back(static_cast<Scalar>(rng.uniform(0.2, 0.9)));
  for (int i = 0; i < 70; ++i) neg.push_back(static_cast<Scalar>(rng.uniform(0.05, 0.6)));
  const lirf::VerdictCalibration c = lirf::fit_verdict_calibration(pos, neg);
  const double tp = 51.0 / 52.0, tn = 1.0 / 72.0;
  auto loss = [&](double a, double b) {
    double l = 1e-9 * a * a;
    auto term = [&](Scalar p, double t, double w) {
      const double s = 1 / (1 + std::exp(-(a * logit(p) + b)));
      l -= w * (t * std::log(s) + (1 - t) * std::log(1 - s));
    };
    for (Scalar p : pos) term(p, tp, 0.5 / 50);
    for (Scalar n : neg) term(n, tn, 0.5 / 70);
    return l;
  };
  const double best = loss(c.a, c.b);
  for (double da : {-0.01, 0.0, 0.01})
    for (double db : {-0.01, 0.0, 0.01}) CHECK(loss(c.a + da, c.b + db) >= best - 1e-12);
}

TEST_CASE("Platt scaling stays finite on saturated, constant and inverted scores") {
  // Scores a float D rounds to 0 and 1.
  const auto sat = lirf::fit_verdict_calibration({1.0f, 1.0f, 0.9f}, {0.0f, 0.0f, 0.2f});
  CHECK(std::isfinite(sat.a));
  CHECK(std::isfinite(sat.b));
  CHECK(sat.a > 0);
  // Nothing separates equal scores: a = 0, and D_cal is the same constant for both classes.
  const auto flat = lirf::fit_verdict_calibration({0.4f, 0.4f}, {0.4f, 0.4f});
  CHECK(std::abs(flat.a) < 1e-6);  // the ridge's doing
  CHECK(std::isfinite(flat.b));
  CHECK(std::abs(flat.b) < 1e-6);
  // A D that scores failures higher: the map turns round (a < 0).
  const auto inverted = lirf::fit_verdict_calibration({0.1f, 0.2f, 0.15f}, {0.7f, 0.8f, 0.9f});
  CHECK(inverted.a < 0);
}

TEST_CASE("Platt scaling rejects empty sets and scores outside zero to one") {
  CHECK(contains(error_text([] { lirf::fit_verdict_calibration({}, {0.1f}); }), "need at least one positive score"));
  CHECK(contains(error_text([] { lirf::fit_verdict_calibration({0.9f}, {}); }), "need at least one negative score"));
  CHECK(contains(error_text([] { lirf::fit_verdict_calibration({1.5f}, {0.1f}); }), "positive scores must be in [0, 1]"));
  CHECK(contains(error_text([] { lirf::fit_verdict_calibration({0.9f}, {std::nanf("")}); }),
                 "negative scores must be in [0, 1]"));
  CHECK(contains(error_text([] { lirf::VerdictCalibration{1, 0}.raw_threshold(1.0); }), "t must be in (0, 1)"));
  ShyD d;
  CHECK(contains(error_text([&] { lirf::CalibratedClassifier<ShyD>(d, lirf::VerdictCalibration{std::nan(""), 0}); }),
                 "a must be finite"));
}

TEST_CASE("a Platt-calibrated D keeps the successes a shy D puts under one half, at the paper's 0.5") {
  ShyD d;
  const lirf::CalibratedClassifier<ShyD> identity(d, lirf::VerdictCalibration{});
  const Vec<3> o(0.1f, 0.0f, 0.0f);
  CHECK(identity.logit(o) == d.logit(o));
  CHECK(identity.probability(o) == d.probability(o));

  lirf::Rng rng(4);
  GuardedWorld world;
  const auto [p, n] = shut_doors(world, rng);
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  lirf::JudgeCalibration c;
  {
    lirf::testing::ArmedScope armed(world.base());  // the fit reads no ground truth
    c = lirf::calibrate_threshold(world, gentle, d, p, n, rng);
  }
  CHECK(world.base().calls() == 0);
  CHECK(c.scaling.a > 0);
  const lirf::CalibratedClassifier<ShyD> d_cal(d, c.scaling);
  std::vector<MiniDoor::State> examples = p;
  examples.insert(examples.end(), n.begin(), n.end());
  CHECK(lirf::evaluate_irf(world, gentle, d, examples, rng).positive_accuracy == 0.0);
  const auto calibrated = lirf::evaluate_irf(world, gentle, d_cal, examples, rng);  // the default judge: D* > 0.5
  CHECK(calibrated.accuracy == 1.0);
  // Verify with it stops on the first success, where the raw D never claims one.
  MiniDoor env;
  TurnOncePolicy pi_t;
  auto pull_once = pull(0.7f);
  env.restore(MiniDoor::State(1, 90 * deg));
  CHECK(lirf::perform_and_verify(env, pi_t, pull_once, d, rng).iterations == 10);
  env.restore(MiniDoor::State(1, 90 * deg));
  const auto r = lirf::perform_and_verify(env, pi_t, pull_once, d_cal, rng);
  CHECK(r.claimed_success);
  CHECK(r.iterations == 2);
  CHECK(env.success());
}
