#pragma once
// DoorState: the whole physical instance of the door worlds (DoorLock and DoorClose), and its
// flat form for checkpoints. A state is everything restore() needs to rebuild the world bit for
// bit, hidden variables included (the lock); see door/world.hpp for what each part means.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "lirf/core/error.hpp"
#include "lirf/envs/bullet/world.hpp"

namespace lirf::envs {

enum class DoorGrasp : std::uint8_t { none, knob, handle };

// The whole physical instance, shared by DoorLock and DoorClose: every body's pose and
// velocity, the grasp, the lock and the last grip command.
struct DoorState {
  std::array<btScalar, 3> frame{};  // door frame centre, world
  bullet::BodyState leaf, knob, hand;
  DoorGrasp grasp = DoorGrasp::none;
  std::array<btScalar, 3> grasp_pivot{};  // grasp point in the grasped body's frame
  bool locked = false;
  btScalar grip = 0;
  friend bool operator==(const DoorState&, const DoorState&) = default;

  // Flat form for checkpoints (lirf's StateCodec picks these up).
  static constexpr Eigen::Index flat_size = 3 + 3 * bullet::body_state_size + 1 + 3 + 1 + 1;
  Eigen::VectorXd to_vector() const {
    bullet::FlatWriter w;
    w.put(frame); w.put(leaf); w.put(knob); w.put(hand);
    w.put(static_cast<int>(grasp)); w.put(grasp_pivot); w.put(locked ? 1 : 0); w.put(grip);
    return w.finish();
  }
  static DoorState from_vector(const Eigen::VectorXd& v) {
    bullet::FlatReader r(v, "DoorState::from_vector", flat_size);
    DoorState s;
    r.get(s.frame); r.get(s.leaf); r.get(s.knob); r.get(s.hand);
    const double g = r.next();
    if (g != 0 && g != 1 && g != 2) throw Error("DoorState::from_vector", "grasp must be 0, 1 or 2", to_text(g));
    s.grasp = static_cast<DoorGrasp>(static_cast<int>(g));
    r.get(s.grasp_pivot); r.get(s.locked); r.get(s.grip);
    return s;
  }
};

}  // namespace lirf::envs
