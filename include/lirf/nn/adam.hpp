#pragma once
// Adam with bias correction (Kingma & Ba 2015), laid out as PyTorch computes it so that
// hyperparameters carry over: p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) + eps).
#include <cmath>
#include <cstdint>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"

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
  Adam() = default;
  Adam(Eigen::Index size, AdamConfig cfg) : cfg_(cfg), m_(Vector::Zero(size)), v_(Vector::Zero(size)) {
    cfg_.validate("Adam");
  }

  // One step on `params` given the gradient `grad` of the loss.
  void step(Vector& params, const Vector& grad) {
    ++t_;
    const auto b1 = static_cast<Scalar>(cfg_.beta1), b2 = static_cast<Scalar>(cfg_.beta2);
    if (cfg_.weight_decay > 0) {
      const auto wd = static_cast<Scalar>(cfg_.weight_decay);
      m_.array() = b1 * m_.array() + (1 - b1) * (grad.array() + wd * params.array());
      v_.array() = b2 * v_.array() + (1 - b2) * (grad.array() + wd * params.array()).square();
    } else {
      m_.array() = b1 * m_.array() + (1 - b1) * grad.array();
      v_.array() = b2 * v_.array() + (1 - b2) * grad.array().square();
    }
    const auto step_size = static_cast<Scalar>(cfg_.lr / (1.0 - std::pow(cfg_.beta1, double(t_))));
    const auto root_c2 = static_cast<Scalar>(std::sqrt(1.0 - std::pow(cfg_.beta2, double(t_))));
    const auto eps = static_cast<Scalar>(cfg_.eps);
    params.array() -= step_size * m_.array() / (v_.array().sqrt() / root_c2 + eps);
  }

  const AdamConfig& config() const { return cfg_; }
  void set_lr(double lr) { require(std::isfinite(lr) && lr > 0, "Adam::set_lr", "lr must be > 0", lr); cfg_.lr = lr; }
  // State, for checkpoints.
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }
  std::int64_t steps() const { return t_; }
  void set_state(const Vector& m, const Vector& v, std::int64_t t) {
    require(m.size() == m_.size() && v.size() == v_.size(), "Adam::set_state",
            "moment size differs from the optimiser's", m.size());
    require(t >= 0, "Adam::set_state", "step count must be >= 0", t);
    m_ = m; v_ = v; t_ = t;
  }

 private:
  AdamConfig cfg_;
  Vector m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace lirf
