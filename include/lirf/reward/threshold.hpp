#pragma once
// Calibrating the success threshold of LIRF+Verify and of the IRF verdict from LIRF's own labels.
//
// Alg. 2 and Table 2 claim success when D(o*) > 0.5, which presumes D is calibrated on the frames
// a probe leaves behind. A single-frame D trained by VICE need not be: on frames the observation
// aliases (a locked and an unlocked closed door) it settles near the GAN equilibrium, about
// 1 / (1 + f) with f the policy's share of such frames relative to P's, and f > 1 wherever the
// policy's outcomes crowd. A sound probe then leaves a true success at D(o*) on either side of
// 0.5, and Verify performs again on a success it should have kept.
//
// calibrate_threshold() runs pi_R from every sigma in P (the user's positives) and in N (pi_T^0's
// outcomes) and returns the threshold that best separates the two sets of D(o*): the largest
// balanced accuracy, and of the thresholds that reach it the middle one (the upper of two). It
// reads no ground truth: P and N are the labels LIRF already has. It returns the Judge it was
// given with the calibrated threshold: pass it to VerifyConfig::judge (and to evaluate_irf to
// score the verdict Verify will use). From the same scores it also fits the Platt scaling of D
// (verdict_calibration.hpp), which keeps the judge's own threshold and calibrates D instead.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/reward/probe.hpp"
#include "lirf/reward/verdict_calibration.hpp"

namespace lirf {

struct ThresholdCalibration {
  Scalar threshold = Judge{}.threshold;
  double positive_rate = 0;  // share of P's scores above the threshold
  double negative_rate = 0;  // share of N's scores at or below it
  double balanced_accuracy() const { return 0.5 * (positive_rate + negative_rate); }
};

// The threshold in [0, 1) that best separates scores `positives` from `negatives` (each in
// [0, 1]). Candidates are 0 and the midpoints between neighbouring distinct scores (and between
// the top score and 1); a score claims success when it is above the threshold, as in Alg. 2.
inline ThresholdCalibration best_threshold(const std::vector<Scalar>& positives, const std::vector<Scalar>& negatives) {
  const char* where = "best_threshold";
  require(!positives.empty(), where, "need at least one positive score", positives.size());
  require(!negatives.empty(), where, "need at least one negative score", negatives.size());
  std::vector<std::pair<Scalar, bool>> all;  // (score, is positive), ascending
  all.reserve(positives.size() + negatives.size());
  for (Scalar p : positives) all.emplace_back(p, true);
  for (Scalar n : negatives) all.emplace_back(n, false);
  for (const auto& [s, positive] : all)
    require(std::isfinite(s) && s >= 0 && s <= 1, where,
            positive ? "positive scores must be in [0, 1]" : "negative scores must be in [0, 1]", s);
  std::sort(all.begin(), all.end());

  // Sweep upwards: at each candidate, pos_below and neg_below count the scores under it.
  const double np = static_cast<double>(positives.size()), nn = static_cast<double>(negatives.size());
  std::vector<ThresholdCalibration> candidates;
  double pos_below = 0, neg_below = 0;
  auto add = [&](Scalar t) {
    ThresholdCalibration c;
    c.threshold = t;
    c.positive_rate = (np - pos_below) / np;
    c.negative_rate = neg_below / nn;
    candidates.push_back(c);
  };
  add(Scalar(0));
  for (std::size_t i = 0; i < all.size(); ++i) {
    (all[i].second ? pos_below : neg_below) += 1;
    if (i + 1 < all.size() && all[i + 1].first == all[i].first) continue;  // ties move together
    const Scalar next = i + 1 < all.size() ? all[i + 1].first : Scalar(1);
    if (all[i].first < Scalar(1)) add(all[i].first + (next - all[i].first) / 2);
  }
  double best = 0;
  for (const auto& c : candidates) best = std::max(best, c.balanced_accuracy());
  std::vector<ThresholdCalibration> tied;
  for (const auto& c : candidates)
    if (c.balanced_accuracy() == best) tied.push_back(c);
  // The rates as Alg. 2 will see them (a midpoint of two neighbouring floats may round onto one).
  ThresholdCalibration c = tied[tied.size() / 2];
  const auto above = [&](const std::vector<Scalar>& v) {
    return static_cast<double>(std::count_if(v.begin(), v.end(), [&](Scalar x) { return x > c.threshold; }));
  };
  c.positive_rate = above(positives) / np;
  c.negative_rate = 1 - above(negatives) / nn;
  return c;
}

// A judge with its threshold calibrated, and how well that threshold separates P from N.
struct JudgeCalibration {
  Judge judge;
  double positive_rate = 0;  // share of P's scores the judge claims as successes
  double negative_rate = 0;  // share of N's scores it does not
  double balanced_accuracy() const { return 0.5 * (positive_rate + negative_rate); }
  // Instead of moving the threshold: D calibrated on the same scores (CalibratedClassifier).
  VerdictCalibration scaling;
};

// Runs pi_R from each sigma in P and in N (restoring it first), scores each run by `judge`'s
// verdict and mode, and returns `judge` with the threshold that best separates the scores, and
// the Platt scaling of D fitted on them.
// Moves `world`; never calls success().
template <InteractiveEnvironment World, class ProbePolicy, class C>
  requires PolicyFor<ProbePolicy, ProbeOf<World>> && Classifier<C, FrameOf<World>>
JudgeCalibration calibrate_threshold(World& world, ProbePolicy& pi_r, const C& d,
                                     const std::vector<typename World::State>& positives,
                                     const std::vector<typename World::State>& negatives, Rng& rng,
                                     const Judge& judge = {}) {
  judge.validate("calibrate_threshold");
  require(!positives.empty(), "calibrate_threshold", "need at least one positive example", positives.size());
  require(!negatives.empty(), "calibrate_threshold", "need at least one negative example", negatives.size());
  auto scores = [&](const std::vector<typename World::State>& examples) {
    std::vector<Scalar> out;
    out.reserve(examples.size());
    for (const auto& sigma : examples) {
      world.restore(sigma);
      out.push_back(probe_verdict(world, pi_r, d, rng, judge));
    }
    return out;
  };
  const std::vector<Scalar> p = scores(positives);
  const std::vector<Scalar> n = scores(negatives);
  const ThresholdCalibration best = best_threshold(p, n);
  JudgeCalibration c;
  c.judge = judge;
  c.judge.threshold = best.threshold;
  c.positive_rate = best.positive_rate;
  c.negative_rate = best.negative_rate;
  c.scaling = fit_verdict_calibration(p, n);
  return c;
}

}  // namespace lirf
