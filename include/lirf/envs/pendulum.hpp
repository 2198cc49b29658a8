#pragma once
// Pendulum: gym's Pendulum-v1, step for step (g = 10, m = l = 1, dt = 0.05, max speed 8,
// max torque 2, 200 steps). The state is integrated in double, as gym does with numpy.
// The action in [-1, 1] is scaled to the torque range [-2, 2].
#include <algorithm>
#include <cmath>
#include <numbers>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"

namespace lirf {

class Pendulum {
 public:
  using Observation = Vec<3>;
  using Action = Vec<1>;
  static constexpr int horizon = 200;
  static constexpr double g = 10.0, m = 1.0, l = 1.0, dt = 0.05;
  static constexpr double max_speed = 8.0, max_torque = 2.0;

  Observation reset(Rng& rng) {
    theta_ = rng.uniform(-std::numbers::pi, std::numbers::pi);
    theta_dot_ = rng.uniform(-1.0, 1.0);
    return observe();
  }

  // Sets the physical state directly (tests, custom starts).
  Observation set_state(double theta, double theta_dot) {
    require_finite(theta, "Pendulum::set_state", "theta");
    require_finite(theta_dot, "Pendulum::set_state", "theta_dot");
    theta_ = theta;
    theta_dot_ = theta_dot;
    return observe();
  }

  Step<Observation> step(const Action& a) {
    require_finite(a[0], "Pendulum::step", "action");
    // gym clips the torque; an action outside [-1, 1] is clipped the same way.
    const double u = std::clamp(static_cast<double>(a[0]) * max_torque, -max_torque, max_torque);
    const double th = angle_normalize(theta_);
    const double cost = th * th + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u;
    double new_dot = theta_dot_ + (3.0 * g / (2.0 * l) * std::sin(theta_) + 3.0 / (m * l * l) * u) * dt;
    new_dot = std::clamp(new_dot, -max_speed, max_speed);
    theta_ += new_dot * dt;
    theta_dot_ = new_dot;
    return {observe(), static_cast<Scalar>(-cost), false};
  }

  Observation observe() const {
    return Observation(static_cast<Scalar>(std::cos(theta_)), static_cast<Scalar>(std::sin(theta_)),
                       static_cast<Scalar>(theta_dot_));
  }
  double theta() const { return theta_; }
  double theta_dot() const { return theta_dot_; }

  // ((x + pi) mod 2pi) - pi with Python's floored modulo, as gym writes it.
  static double angle_normalize(double x) {
    double r = std::fmod(x + std::numbers::pi, 2.0 * std::numbers::pi);
    if (r < 0) r += 2.0 * std::numbers::pi;
    return r - std::numbers::pi;
  }

 private:
  double theta_ = 0.0, theta_dot_ = 0.0;
};

static_assert(Environment<Pendulum>);

}  // namespace lirf
