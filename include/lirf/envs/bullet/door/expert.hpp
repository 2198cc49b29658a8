#pragma once
// DoorLockExpert: the door's scripted task controller, with privileged (ground-truth) access.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/door/world.hpp"

namespace lirf::envs {

// Scripted task expert with privileged (ground-truth) access: stands for the GT-state expert
// of the paper (GAIfO's demonstrator) and proves the task solvable. Push the door shut, take
// the knob, turn the latch to 0°, let go.
class DoorLockExpert {
 public:
  using Action = DoorLock::Action;  // DoorClose's is the same type
  template <DoorGoal G>
  typename Door<G>::Action act(const Door<G>& world, Rng& /*rng*/) const {
    using S = DoorSpec;
    typename Door<G>::Action a = Door<G>::Action::Zero();
    const Vec<3> hand = world.hand_position();
    const double phi = world.door_angle();
    auto move_to = [&](const Vec<3>& target) {
      const Vec<3> v = (target - hand) / (S::max_speed * S::control_dt);
      for (int i = 0; i < 3; ++i) a[i] = std::clamp(v[i], Scalar(-1), Scalar(1));
    };

    if (world.locked()) {
      a[4] = -1;  // done: let go and stay
      return a;
    }
    if (phi > push_until) {
      if (world.grasp() != DoorGrasp::none) {
        a[4] = -1;
        return a;
      }
      const Vec<3> frame = world.frame_position();
      const Vec<3> hinge = frame + Vec<3>(-S::leaf_half[0], 0, 0);
      auto on_leaf = [&](double angle, double off_face) {
        const Vec<3> d(Scalar(std::cos(angle)), Scalar(-std::sin(angle)), 0);
        const Vec<3> n(Scalar(-std::sin(angle)), Scalar(-std::cos(angle)), 0);
        return Vec<3>(hinge + Scalar(push_radius) * d + Scalar(off_face) * n +
                      Vec<3>(0, 0, Scalar(push_height)));
      };
      const double contact = S::hand_radius + S::leaf_half[1];
      const Vec<3> n(Scalar(-std::sin(phi)), Scalar(-std::cos(phi)), 0);
      const Vec<3> d(Scalar(std::cos(phi)), Scalar(-std::sin(phi)), 0);
      const Vec<3> rel = hand - hinge;
      const bool at_leaf = rel.dot(n) < contact + 0.03 &&
                           std::abs(rel.dot(d) - push_radius) < 0.05 &&
                           std::abs(rel[2] - push_height) < 0.05;
      // Approach a point just in front of the leaf, then push it round towards closed.
      if (at_leaf) move_to(on_leaf(std::max(phi - 0.4, -0.05), contact - 0.01));
      else move_to(on_leaf(phi, contact + 0.02));
      a[4] = -1;
      return a;
    }
    // Closed: take the knob and turn the latch towards 0°.
    const Vec<3> knob = world.knob_position();
    move_to(knob);
    if (world.grasp() == DoorGrasp::handle) {
      a[4] = -1;
    } else if (world.grasp() == DoorGrasp::none) {
      a[4] = (knob - hand).norm() < 0.02 ? 1 : 0;
    } else {
      a[4] = 1;
      const double per_step = S::max_roll_rate * S::control_dt;
      a[3] = Scalar(std::clamp(-world.latch_angle() / per_step, -1.0, 1.0));
    }
    return a;
  }

 private:
  static constexpr double push_until = 0.5 * std::numbers::pi / 180;
  static constexpr double push_radius = 0.22;   // m from the hinge
  static constexpr double push_height = -0.10;  // m below the knob
};

}  // namespace lirf::envs
