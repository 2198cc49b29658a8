#pragma once
// Adam with bias correction (Kingma & Ba 2015), laid out as PyTorch computes it so that
// hyperparameters carry over: p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) + eps).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"
#include "lirf/nn/gemm.hpp"
#include "lirf/nn/network.hpp"

namespace lirf {

struct AdamConfig {
  double lr = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;  // L2 penalty added to the gradient (torch.optim.Adam semantics)

  void validate(const char* where) const {
    require(std::isfinite(lr) && lr > 0, where, "Adam lr must be finite and > 0", lr);
    require(beta1 >= 0 && beta1 < 1, where, "Adam beta1 must be in [0, 1)", beta1);
    require(beta2 >= 0 && beta2 < 1, where, "Adam beta2 must be in [0, 1)", beta2);
    require(std::isfinite(eps) && eps > 0, where, "Adam eps must be finite and > 0", eps);
    require(std::isfinite(weight_decay) && weight_decay >= 0, where,
            "Adam weight_decay must be finite and >= 0", weight_decay);
  }
};

class Adam {
 public:
  // The largest step count set_state() takes: 2^62 leaves 2^62 more steps before the count
  // could overflow (about 146 years at a billion steps a second), so no run can reach it.
  static constexpr std::int64_t max_steps = std::int64_t{1} << 62;

  Adam() = default;
  Adam(Eigen::Index size, AdamConfig cfg) : cfg_(cfg), m_(Vector::Zero(size)), v_(Vector::Zero(size)) {
    cfg_.validate("Adam");
  }

  // One step on `params` (a network's params(), or any Vector) given the gradient `grad`.
  void step(Eigen::Ref<Vector> params, const Vector& grad) {
    step(params, grad, [](auto&& f0, auto&& f1) {
      f0();
      f1();
    });
  }
  // The same, with the elements split into two ranges that `halves(f0, f1)` may run side by side
  // (Sac's lanes). The split falls on a whole SIMD packet, so every element takes the same
  // instructions as in one pass and the numbers do not depend on how the halves are run.
  template <class Halves> void step(Eigen::Ref<Vector> params, const Vector& grad, const Halves& halves) {
    if (params.size() != m_.size() || grad.size() != m_.size())
      throw Error("Adam::step", "parameter or gradient size differs from the optimiser's " + to_text(m_.size()),
                  to_text(params.size()) + " and " + to_text(grad.size()));
    if (t_ == std::numeric_limits<std::int64_t>::max())
      throw Error("Adam::step", "step count would overflow", to_text(t_));
    ++t_;
    Step s;
    s.b1 = static_cast<Scalar>(cfg_.beta1);
    s.b2 = static_cast<Scalar>(cfg_.beta2);
    s.c1 = 1 - s.b1;
    s.c2 = 1 - s.b2;
    s.wd = static_cast<Scalar>(cfg_.weight_decay);
    s.decay = cfg_.weight_decay > 0;
    s.step_size = static_cast<Scalar>(cfg_.lr / (1.0 - std::pow(cfg_.beta1, double(t_))));
    s.inv_root_c2 = static_cast<Scalar>(1.0 / std::sqrt(1.0 - std::pow(cfg_.beta2, double(t_))));
    s.eps = static_cast<Scalar>(cfg_.eps);
    const Eigen::Index n = m_.size();
    const Eigen::Index mid = std::min(n, (n / 2 + gemm::width - 1) / gemm::width * gemm::width);
    Scalar* p = params.data();
    const Scalar* g = grad.data();
    halves([&] { apply(s, p, g, 0, mid, n); }, [&] { apply(s, p, g, mid, n, n); });
  }

  const AdamConfig& config() const { return cfg_; }
  void set_lr(double lr) { require(std::isfinite(lr) && lr > 0, "Adam::set_lr", "lr must be > 0", lr); cfg_.lr = lr; }
  // State, for checkpoints.
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }
  std::int64_t steps() const { return t_; }
  // Restores the state saved from first_moment(), second_moment() and steps(); refuses (and
  // changes nothing) unless the sizes match, the step count is in [0, max_steps], the first
  // moments are finite and the second moments finite and >= 0, so that a damaged or hostile
  // checkpoint cannot make the next step undefined (an overflowing count) or poison the
  // parameters (a NaN, or the square root of a negative second moment).
  void set_state(const Vector& m, const Vector& v, std::int64_t t) {
    const char* w = "Adam::set_state";
    if (m.size() != m_.size() || v.size() != v_.size())
      throw Error(w, "moment size differs from the optimiser's " + to_text(m_.size()),
                  to_text(m.size()) + " and " + to_text(v.size()));
    if (t < 0 || t > max_steps)
      throw Error(w, "step count must be in [0, " + std::to_string(max_steps) + "]", std::to_string(t));
    require_finite(m, w, "first moment");
    require_each(v, [](Scalar x) { return std::isfinite(x) && x >= 0; }, w, "second moment must be finite and >= 0");
    m_ = m; v_ = v; t_ = t;
  }

 private:
  // The constants of one step.
  struct Step {
    Scalar b1, c1, b2, c2, wd, step_size, inv_root_c2, eps;
    bool decay;
  };

  // Elements [begin, end) of n: whole SIMD packets while a packet fits before n (one pass over the
  // four vectors; Eigen expressions would make three), then the scalar tail. A plain loop does not
  // vectorise: std::sqrt may set errno. `begin` is a multiple of the packet width.
  void apply(const Step& s, Scalar* p, const Scalar* g, Eigen::Index begin, Eigen::Index end, Eigen::Index n) {
    namespace ei = Eigen::internal;
    using P = gemm::Packet;
    constexpr int w = gemm::width;
    Scalar* m = m_.data();
    Scalar* v = v_.data();
    const Eigen::Index packets_end = std::min(end, n / w * w);
    Eigen::Index i = begin;
    for (; i + w <= packets_end; i += w) {
      P gi = ei::ploadu<P>(g + i);
      if (s.decay) gi = ei::pmadd(ei::pset1<P>(s.wd), ei::ploadu<P>(p + i), gi);
      P mi = ei::ploadu<P>(m + i), vi = ei::ploadu<P>(v + i), pi = ei::ploadu<P>(p + i);
      update(pi, mi, vi, gi, s);
      ei::pstoreu(p + i, pi); ei::pstoreu(m + i, mi); ei::pstoreu(v + i, vi);
    }
    for (; i < end; ++i) {
      Scalar gi = g[i];
      if (s.decay) gi = ei::pmadd(s.wd, p[i], gi);
      update(p[i], m[i], v[i], gi, s);
    }
  }

  template <class P>
  static void update(P& p, P& m, P& v, const P& g, const Step& s) {
    namespace ei = Eigen::internal;
    const auto k = [](Scalar x) { return ei::pset1<P>(x); };
    m = ei::padd(ei::pmul(k(s.b1), m), ei::pmul(k(s.c1), g));
    v = ei::padd(ei::pmul(k(s.b2), v), ei::pmul(k(s.c2), ei::pmul(g, g)));
    const P denom = ei::padd(ei::pmul(ei::psqrt(v), k(s.inv_root_c2)), k(s.eps));
    p = ei::psub(p, ei::pdiv(ei::pmul(k(s.step_size), m), denom));
  }

  AdamConfig cfg_;
  Vector m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace lirf
