#pragma once
// The SAC actor's distribution: u ~ N(mu, sigma^2), a = tanh(u), with the change-of-variables
// correction log pi(a) = log N(u) - sum log(1 - tanh(u)^2). The correction is evaluated as
// 2 (log 2 - u - softplus(-2u)), exact and stable where 1 - tanh^2 underflows.
// Sampling is reparameterised (u = mu + sigma * eps) so gradients flow into mu and log sigma.
#include <cmath>
#include <numbers>

#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

template <int ActDim>
class SquashedGaussian {
 public:
  Scalar log_std_min = -20, log_std_max = 2;  // SB3's clamp of the log standard deviation

  // head: 2A x B network output, rows [0, A) = mean, rows [A, 2A) = log sigma (before clamp).
  void sample(const Matrix& head, Rng& rng) {
    draw(head.cols(), rng);
    apply(head);
  }

  // sample() in two halves: draw the noise for a batch of b, later apply it to a head. Sac
  // draws on one thread in a fixed order and applies on either lane.
  void draw(Eigen::Index b, Rng& rng) {
    resize(b);
    for (Eigen::Index j = 0; j < b; ++j)
      for (int i = 0; i < ActDim; ++i) eps_(i, j) = static_cast<Scalar>(rng.normal());
  }
  void apply(const Matrix& head) {
    if (head.cols() != eps_.cols())
      throw Error("SquashedGaussian::apply", "head columns differ from the drawn noise's " + to_text(eps_.cols()),
                  to_text(head.cols()));
    evaluate(head);
  }

  // The same, with given standard-normal noise eps (A x B): for exploration noise of the
  // caller's own (Sac::collect_action), tests and replays. Any Eigen matrix or vector: a
  // fixed-size one is copied in without a temporary.
  template <class Eps>
  void sample_with(const Matrix& head, const Eigen::MatrixBase<Eps>& eps) {
    resize(head.cols());
    eps_ = eps;
    evaluate(head);
  }

  // The mode: tanh(mean). No gradient bookkeeping.
  template <class Out> static void mode(const Matrix& head, Out&& action) {
    action = head.topRows(ActDim).array().tanh().matrix();
  }

  // Given dL/da (A x B) and dL/dlogpi (1 x B), writes dL/dhead (2A x B).
  void backward(const Matrix& d_action, const Matrix& d_log_prob, Matrix& d_head) const {
    d_head.resize(2 * ActDim, action_.cols());
    // dL/du = dL/da (1 - a^2) + dL/dlogpi * 2a   (d/du of -log(1 - tanh^2 u) is 2 tanh u)
    auto du = d_head.topRows(ActDim);
    du.array() = d_action.array() * (1 - action_.array().square()) +
                 2 * action_.array() * d_log_prob.replicate(ActDim, 1).array();
    // d log pi / d log sigma = -1 directly, plus sigma * eps through u; zero where clamped.
    d_head.bottomRows(ActDim).array() =
        (du.array() * std_.array() * eps_.array() - d_log_prob.replicate(ActDim, 1).array()) *
        unclamped_.array();
  }

  const Matrix& action() const { return action_; }      // A x B, in (-1, 1)
  const Matrix& log_prob() const { return log_prob_; }  // 1 x B

 private:
  void resize(Eigen::Index b) {
    eps_.resize(ActDim, b); log_std_.resize(ActDim, b); std_.resize(ActDim, b);
    unclamped_.resize(ActDim, b); u_.resize(ActDim, b); action_.resize(ActDim, b);
    log_prob_.resize(1, b);
    if constexpr (ActDim > 1) terms_.resize(ActDim, b);
  }

  void evaluate(const Matrix& head) {
    // Contiguous copies of the two halves: a block of A of the 2A rows is strided, and Eigen
    // then evaluates the element-wise math below one scalar (libm call) at a time.
    log_std_ = head.bottomRows(ActDim);
    u_ = head.topRows(ActDim);
    const Eigen::Index n = log_std_.size();
    const Scalar* raw = log_std_.data();
    Scalar* open = unclamped_.data();
    for (Eigen::Index i = 0; i < n; ++i) open[i] = raw[i] >= log_std_min && raw[i] <= log_std_max ? Scalar(1) : Scalar(0);
    log_std_.array() = log_std_.array().max(log_std_min).min(log_std_max);
    std_.array() = log_std_.array().exp();
    u_.array() += std_.array() * eps_.array();
    action_.array() = u_.array().tanh();
    constexpr Scalar half_log_2pi = Scalar(0.9189385332046727);
    constexpr Scalar log2 = Scalar(std::numbers::ln2);
    // softplus(-2u) = log(1 + exp(-2u)), computed without overflow. log1p(e) as
    // log(w) - ((w - 1) - e) / w with w = 1 + e, which corrects the rounding of w (and is e
    // where w rounds to 1); unlike Eigen's log1p and select() it vectorises.
    const auto m2u = -2 * u_.array();
    const auto e = (-(m2u.abs())).exp();
    const auto w = 1 + e;
    const auto log1p_e = w.log() - ((w - 1) - e) / w;
    const auto softplus = m2u.max(Scalar(0)) + log1p_e;
    const auto log_det = 2 * (log2 - u_.array() - softplus);
    const auto terms = -Scalar(0.5) * eps_.array().square() - log_std_.array() - half_log_2pi - log_det;
    if constexpr (ActDim == 1) {
      log_prob_.array() = terms;
    } else {
      terms_.array() = terms;
      log_prob_ = terms_.colwise().sum();
    }
  }

  Matrix eps_, log_std_, std_, unclamped_, u_, action_, log_prob_, terms_;
};

}  // namespace lirf
