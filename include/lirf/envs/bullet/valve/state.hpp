#pragma once
// ScrewValveState: the whole physical instance of ScrewValve, and its flat form for
// checkpoints. A state is everything restore() needs to rebuild the world bit for bit, hidden
// variables included (the engaged motor); see valve/world.hpp for what each part means.
#include <array>

#include <Eigen/Core>

#include "lirf/core/error.hpp"
#include "lirf/envs/bullet/world.hpp"

namespace lirf::envs {

// ScrewValve::State: the world between two control steps.
struct ScrewValveState {
  static constexpr int num_joints = 9;  // three fingers of three joints

  std::array<btScalar, num_joints> joint_position{};  // rad
  std::array<btScalar, num_joints> joint_velocity{};  // rad/s
  btScalar valve_angle = 0;     // clockwise from the start mark, seen from above (rad)
  btScalar valve_velocity = 0;  // rad/s, clockwise positive
  bool engaged = false;         // the motor holds the valve: the screw is tight (hidden)
  bool operator==(const ScrewValveState&) const = default;

  // Flat form for checkpoints (lirf's StateCodec picks these up).
  static constexpr Eigen::Index flat_size = 2 * num_joints + 3;
  Eigen::VectorXd to_vector() const {
    bullet::FlatWriter w;
    w.put(joint_position); w.put(joint_velocity);
    w.put(valve_angle); w.put(valve_velocity); w.put(engaged ? 1 : 0);
    return w.finish();
  }
  static ScrewValveState from_vector(const Eigen::VectorXd& v) {
    bullet::FlatReader r(v, "ScrewValve::State::from_vector", flat_size);
    ScrewValveState s;
    r.get(s.joint_position); r.get(s.joint_velocity);
    r.get(s.valve_angle); r.get(s.valve_velocity); r.get(s.engaged);
    return s;
  }
};

}  // namespace lirf::envs
