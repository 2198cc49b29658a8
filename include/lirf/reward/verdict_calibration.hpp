#pragma once
// Calibrating D on the verdicts, so that the paper's D* > 0.5 means what it says.
//
// Alg. 2 and Table 2 claim success when D(o*) > 0.5. That reads D(o*) as a probability of
// success, which D, trained by VICE on frames of the task (not on the frames a probe leaves
// behind), need not be: on the door a locked door after pi_R's pull sits near 0.5 (threshold.hpp
// says why). Platt scaling (Platt 1999) fits the map a D* should have been through:
//
//   D_cal(o) = sigmoid(a * logit D(o) + b),
//
// with (a, b) the logistic regression of the label on logit D* over pi_R's runs from P (label 1)
// and from N (label 0): the same runs calibrate_threshold scores, LIRF's own labels, no ground
// truth. Both classes weigh the same (each 1/2 in all), so that D_cal = 0.5 is the boundary of a
// balanced set, the set Table 2 scores; and the targets are Platt's smoothed ones,
// (n+ + 1)/(n+ + 2) and 1/(n- + 2), which keep (a, b) finite when P and N separate perfectly.
//
// With a > 0 the map is increasing, so D_cal(o*) > 0.5 is the same decision as
// D(o*) > raw_threshold(): as a decision it is a threshold on the raw D*, chosen by likelihood
// rather than by counting (best_threshold). What it adds is a D* that reads as a probability
// wherever it is used, at the paper's one threshold, and one object to apply to D:
// CalibratedClassifier<C> is a Classifier like D, accepted wherever D is.
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/reward/classifier.hpp"

namespace lirf {

struct VerdictCalibration {
  double a = 1, b = 0;  // D_cal = sigmoid(a logit D + b); (1, 0) leaves D as it is

  double calibrated_logit(double logit) const { return a * logit + b; }

  // The raw D* at which D_cal crosses t (default: the paper's 0.5). With a > 0, D_cal > t
  // exactly when D > raw_threshold(t); with a < 0 when D is below it; with a = 0, never or always.
  double raw_threshold(double t = 0.5) const {
    require(t > 0 && t < 1, "VerdictCalibration::raw_threshold", "t must be in (0, 1)", t);
    if (a == 0) return NAN;
    const double z = (std::log(t) - std::log1p(-t) - b) / a;
    return 1 / (1 + std::exp(-z));
  }

  void validate(const char* where = "VerdictCalibration") const {
    require(std::isfinite(a), where, "a must be finite", a);
    require(std::isfinite(b), where, "b must be finite", b);
  }

  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<VerdictCalibration>() == 2, "VerdictCalibration has another field: add it to visit_fields");
    v("a", a);
    v("b", b);
  }
};

namespace verdict_calibration_detail {
// logit of a score D* in [0, 1]. A float D rounds to 0 or 1 past |logit| of about 17 (to 1) and
// 87 (to 0); such a score is read as the largest logit its float can carry, which is how
// confident D was at least.
inline double logit_of(Scalar p) {
  const double lo = std::numeric_limits<Scalar>::min(), hi = 1 - std::numeric_limits<Scalar>::epsilon() / 2;
  const double q = p < lo ? lo : (p > hi ? hi : double(p));
  return std::log(q) - std::log1p(-q);
}
inline double log_sigmoid(double z) { return z >= 0 ? -std::log1p(std::exp(-z)) : z - std::log1p(std::exp(z)); }
}  // namespace verdict_calibration_detail

// The Platt scaling of scores `positives` (pi_R's D* from P) against `negatives` (from N): the
// (a, b) of least weighted cross-entropy, by Newton's method with a backtracking line search
// (the loss is convex). A ridge of 1e-9 a^2 keeps the problem well posed when every score is the
// same (then a = 0 and D_cal is constant: no threshold separates such scores).
inline VerdictCalibration fit_verdict_calibration(const std::vector<Scalar>& positives,
                                                  const std::vector<Scalar>& negatives) {
  const char* where = "fit_verdict_calibration";
  require(!positives.empty(), where, "need at least one positive score", positives.size());
  require(!negatives.empty(), where, "need at least one negative score", negatives.size());
  struct Point {
    double x, t, w;
  };
  std::vector<Point> pts;
  pts.reserve(positives.size() + negatives.size());
  const double np = double(positives.size()), nn = double(negatives.size());
  for (Scalar p : positives) {
    require(std::isfinite(p) && p >= 0 && p <= 1, where, "positive scores must be in [0, 1]", p);
    pts.push_back({verdict_calibration_detail::logit_of(p), (np + 1) / (np + 2), 0.5 / np});
  }
  for (Scalar n : negatives) {
    require(std::isfinite(n) && n >= 0 && n <= 1, where, "negative scores must be in [0, 1]", n);
    pts.push_back({verdict_calibration_detail::logit_of(n), 1 / (nn + 2), 0.5 / nn});
  }
  constexpr double ridge = 1e-9;
  const auto loss = [&](double a, double b) {
    double l = ridge * a * a;
    for (const auto& q : pts) {
      const double z = a * q.x + b;
      l -= q.w * (q.t * verdict_calibration_detail::log_sigmoid(z) + (1 - q.t) * verdict_calibration_detail::log_sigmoid(-z));
    }
    return l;
  };
  double a = 1, b = 0, l = loss(a, b);
  for (int it = 0; it < 100; ++it) {
    double ga = 2 * ridge * a, gb = 0, haa = 2 * ridge, hab = 0, hbb = 0;
    for (const auto& q : pts) {
      const double z = a * q.x + b, s = 1 / (1 + std::exp(-z)), r = q.w * (s - q.t), h = q.w * s * (1 - s);
      ga += r * q.x, gb += r;
      haa += h * q.x * q.x, hab += h * q.x, hbb += h;
    }
    if (std::abs(ga) + std::abs(gb) < 1e-12) break;
    const double det = haa * hbb - hab * hab;
    // Newton's step where the Hessian is positive definite; the gradient's otherwise.
    double da = -ga, db = -gb;
    if (det > 1e-18 * (haa * hbb + 1e-300)) da = -(hbb * ga - hab * gb) / det, db = -(haa * gb - hab * ga) / det;
    double step = 1, next = loss(a + da, b + db);
    while (!(next <= l) && step > 1e-10) step /= 2, next = loss(a + step * da, b + step * db);
    if (!(next <= l)) break;  // no descent left: at the minimum to float precision
    const double moved = std::abs(step * da) + std::abs(step * db);
    a += step * da, b += step * db, l = next;
    if (moved < 1e-12 * (1 + std::abs(a) + std::abs(b))) break;
  }
  VerdictCalibration c{a, b};
  c.validate(where);
  return c;
}

// D with its verdicts calibrated: a Classifier on the same observations, whose logit is
// a * logit D + b. It holds a reference to D: D must outlive it.
template <class C>
class CalibratedClassifier {
 public:
  using Observation = typename C::Observation;

  CalibratedClassifier(const C& d, const VerdictCalibration& c) : d_(d), c_((c.validate("CalibratedClassifier"), c)) {}

  Scalar logit(const Observation& o) const {
    return static_cast<Scalar>(c_.calibrated_logit(static_cast<double>(d_.logit(o))));
  }
  Scalar probability(const Observation& o) const { return sigmoid(logit(o)); }

  const VerdictCalibration& calibration() const { return c_; }
  const C& uncalibrated() const { return d_; }

 private:
  const C& d_;
  VerdictCalibration c_;
};

}  // namespace lirf
