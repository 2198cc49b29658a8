#pragma once
// ScrewValve: the paper's real-robot screw tightening task (ROBEL D'Claw turning a 4-prong valve
// with a motor underneath), simulated in Bullet.
//
// A fixed-base three-finger claw (9 joints: per finger abduction, two flexions; ROBEL limits
// +-0.48, +-pi/3, +-pi/2 rad) hangs above a 4-prong valve on a vertical hinge. The claw is
// position-controlled at 10 Hz: an action in [-1, 1]^9 is a joint target scaled to the joint
// range, tracked by velocity-limited, torque-limited servos. The valve turns freely against light
// friction until it has been turned 180 degrees clockwise (seen from above) from its start near
// 0; then the motor underneath engages and holds it there, like a tight screw: the claw cannot
// move it any more. Success is the engaged motor.
//
// Observation (11): the 9 joint angles (rad), then the valve angle modulo 90 degrees encoded as
// (sin 4 theta, cos 4 theta): a 4-prong valve looks the same every quarter turn, so a tight valve
// (theta = 180 degrees) looks exactly like an untouched one (theta = 0). Only a history of
// observations (lirf::History) or an interaction tells them apart. The classifier's frame is the
// valve part alone (frame()).
//
// Every control step starts from a Bullet world freshly built from state(), so restore(s)
// followed by the same actions replays bit for bit.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "lirf/core/action.hpp"
#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/replay.hpp"
#include "lirf/envs/bullet/valve/state.hpp"
#include "lirf/envs/bullet/world.hpp"
#include "lirf/viz/recording.hpp"

namespace lirf::envs {

class ScrewValve {
 public:
  static constexpr int num_fingers = 3, num_joints = ScrewValveState::num_joints;
  using Observation = Vec<num_joints + 2>;
  using Action = Vec<num_joints>;  // joint targets, finger by finger, scaled to the joint ranges
  static constexpr int horizon = 80;  // 8 s at 10 Hz

  // ---- the physical set-up ----------------------------------------------------------------
  static constexpr double dt = 1.0 / 240.0;
  static constexpr int substeps = 24;  // physics steps per control step: 10 Hz control
  // ROBEL D'Claw joint limits, per finger: abduction, proximal flexion, distal flexion.
  static constexpr std::array<double, 3> joint_limit{0.48, std::numbers::pi / 3, std::numbers::pi / 2};
  // Servos: track the target with time constant `servo_tau`, no faster than `max_speed`, with
  // no more than `max_torque` (a Dynamixel XM430 does about 4.8 rad/s and 3 N m). The speed
  // also keeps a good gait under 45 degrees of valve turn per control step, so that the
  // 90-degree-periodic valve observation can follow it.
  static constexpr double max_speed = 4.0, servo_tau = 0.03, max_torque = 2.0;
  // Geometry (m): fingers hang from a plate at `mount_height`, `mount_radius` from the valve axis.
  static constexpr double mount_height = 0.20, mount_radius = 0.065;
  static constexpr double bracket = 0.02, proximal = 0.068, distal = 0.07, finger_radius = 0.01;
  static constexpr double valve_height = 0.045;  // hinge height, middle of the prongs
  static constexpr double prong_length = 0.09, prong_half_width = 0.008, prong_half_height = 0.02;
  // The valve: free with light friction, then locked by a motor once tightened.
  static constexpr double valve_friction = 0.15;  // N m: stops the valve coasting
  static constexpr double lock_torque = 100.0;    // N m
  static constexpr double tightened = std::numbers::pi;  // clockwise turn that engages the motor
  static constexpr double start_range = 0.2;            // start angle is 0 +- this (rad)

  using State = ScrewValveState;

  // The claw's rest pose: fingers opened outwards, clear of the prongs.
  static constexpr std::array<double, 3> home{0.0, -0.55, 0.0};

  // ---- the IRF's view: the same claw and valve -----------------------------------------------
  // Same observation (so the task's success classifier judges it) and the same 9-D claw action.
  class Probe {
   public:
    using Observation = ScrewValve::Observation;
    using Action = ScrewValve::Action;
    static constexpr int horizon = 20;

    explicit Probe(ScrewValve& world) : world_(&world) {}
    // Moves only the claw back to its rest pose; the valve keeps its angle, speed and lock.
    Observation reset(Rng&) {
      world_->restore(claw_at_rest(world_->state()));
      world_->record(viz::Recorder::Event::probe_reset);
      return observe();
    }
    Step<Observation> step(const Action& a) { return world_->step(a, "ScrewValve::Probe::step"); }
    Observation observe() const { return world_->observe(); }
    ScrewValve& world() const { return *world_; }

   private:
    ScrewValve* world_;
  };

  ScrewValve() { build(rest_state(0)); }

  // The claw at rest, the valve loose at 0 +- 0.2 rad.
  Observation reset(Rng& rng) {
    build(rest_state(rng.uniform(-start_range, start_range)));
    record(viz::Recorder::Event::reset);
    return observe();
  }

  Step<Observation> step(const Action& action) { return step(action, "ScrewValve::step"); }

  // A task episode from the world as it is (lirf::resume: LIRF+Verify's re-perform): the claw
  // starts from its rest pose, as after reset() and as the probe does; the valve keeps its
  // angle, speed and lock.
  Observation resume(Rng&) {
    restore(claw_at_rest(state()));
    record(viz::Recorder::Event::resume);
    return observe();
  }

  static State claw_at_rest(State s) {
    for (int j = 0; j < num_joints; ++j) {
      s.joint_position[j] = btScalar(home[j % 3]);
      s.joint_velocity[j] = 0;
    }
    return s;
  }

  // The classifier's frame (lirf::frame): the valve as seen, (sin 4 theta, cos 4 theta), without
  // the claw. Where the claw happens to be says nothing about the screw, and judging it would
  // make D(o*) depend on where a probe leaves the fingers.
  using Frame = Vec<2>;
  Frame frame() const { return observe().template tail<2>(); }

  Observation observe() const {
    Observation o;
    for (int j = 0; j < num_joints; ++j) o[j] = Scalar(state_.joint_position[j]);
    o[num_joints] = Scalar(std::sin(4.0 * state_.valve_angle));
    o[num_joints + 1] = Scalar(std::cos(4.0 * state_.valve_angle));
    return o;
  }

  // Between control steps state_ is the exact record of the world (captured after the last
  // physics step, or what was restored).
  State state() const { return state_; }

  Observation restore(const State& s) {
    const char* where = "ScrewValve::restore";
    for (int j = 0; j < num_joints; ++j) {
      require_finite(s.joint_position[j], where, "joint position");
      require_finite(s.joint_velocity[j], where, "joint velocity");
    }
    require_finite(s.valve_angle, where, "valve angle");
    require_finite(s.valve_velocity, where, "valve velocity");
    build(s);
    return observe();
  }

  // Ground truth: the screw is tight.
  bool success() const { return state_.engaged; }

  // The user's actionable positive example: a tightened valve, the claw at rest somewhere in
  // its open poses (clear of the prongs), so that examples vary.
  State sample_success(Rng& rng) const {
    State s = rest_state(tightened);
    s.engaged = true;
    for (int f = 0; f < num_fingers; ++f) {
      s.joint_position[3 * f] = btScalar(rng.uniform(-joint_limit[0], joint_limit[0]));
      s.joint_position[3 * f + 1] = btScalar(home[1] + rng.uniform(-0.15, 0.15));
      s.joint_position[3 * f + 2] = btScalar(home[2] + rng.uniform(-0.3, 0.1));
    }
    return s;
  }

  Probe probe() { return Probe(*this); }

  // Maps joint angles (rad) to the action that targets them.
  static Action action_for(const std::array<double, num_joints>& q) {
    Action a;
    for (int j = 0; j < num_joints; ++j) a[j] = Scalar(q[j] / joint_limit[j % 3]);
    return a;
  }

  // Physics steps simulated since construction (for benchmarks).
  long long physics_steps() const { return physics_steps_; }

  // ---- replay recording (lirf/viz/recording.hpp) ----------------------------------------------
  // The parts drawn: the mounting plate, the motor housing and a table, per finger its three links, the
  // valve's two crossed bars, and a mark on one prong (for the viewer: the observation sees the
  // valve only modulo a quarter turn).
  std::vector<viz::BodyShape> replay_shapes() const {
    std::vector<viz::BodyShape> parts{
        viz::cylinder("mounting plate", mount_radius + 0.03, 0.006, {0.35, 0.35, 0.38}),
        viz::cylinder("motor housing", 0.03, 0.01, {0.3, 0.3, 0.32}),
        viz::box("table", {0.2, 0.2, 0.005}, {0.86, 0.86, 0.83}),
        viz::box("valve, bar 1", {prong_length, prong_half_width, prong_half_height}, {0.9, 0.45, 0.1}),
        viz::box("valve, bar 2", {prong_half_width, prong_length, prong_half_height}, {0.9, 0.45, 0.1}),
        viz::marked(viz::sphere("start mark", 0.012, {0.15, 0.75, 0.3}),
                    "on one prong, for you: the robot sees the valve only modulo 90 degrees, so a tight valve "
                    "(turned 180 degrees) looks like an untouched one")};
    for (int f = 0; f < num_fingers; ++f) {
      const std::string finger = "finger " + std::to_string(f) + ", ";
      parts.push_back(viz::sphere(finger + "bracket", finger_radius, {0.2, 0.2, 0.22}));
      parts.push_back(viz::capsule(finger + "proximal", finger_radius * 1.2, proximal / 2, {0.25, 0.45, 0.85}));
      parts.push_back(viz::capsule(finger + "distal", finger_radius, (distal - finger_radius) / 2, {0.2, 0.6, 0.95}));
    }
    return parts;
  }
  void replay_poses(std::span<viz::Pose> out) const {
    const btMatrix3x3 identity = btMatrix3x3::getIdentity();
    out[0] = bullet::to_pose(btTransform(identity, btVector3(0, 0, btScalar(mount_height + 0.006))));
    out[1] = bullet::to_pose(btTransform(identity, btVector3(0, 0, btScalar(0.01))));
    out[2] = bullet::to_pose(btTransform(identity, btVector3(0, 0, btScalar(-0.005))));
    const btTransform& valve = physics_.valve->getLink(0).m_collider->getWorldTransform();
    out[3] = out[4] = bullet::to_pose(valve);
    out[5] = bullet::to_pose(valve * btTransform(identity, btVector3(btScalar(prong_length - 0.01), 0,
                                                                     btScalar(prong_half_height + 0.008))));
    for (int f = 0; f < num_fingers; ++f)
      for (int k = 0; k < 3; ++k)
        out[6 + 3 * f + k] = bullet::to_pose(physics_.finger[f]->getLink(k).m_collider->getWorldTransform());
  }
  // Records every later step into `r` (nullptr: none); the world's name and parts first.
  void attach(viz::Recorder* r) {
    recorder_ = r;
    if (r) r->describe("ScrewValve", replay_shapes());
  }

 private:
  void record(viz::Recorder::Event e) const {
    if (recorder_) [[unlikely]] recorder_->record(e, *this);
  }

  static State rest_state(double valve_angle) {
    State s;
    for (int j = 0; j < num_joints; ++j) s.joint_position[j] = btScalar(home[j % 3]);
    s.valve_angle = btScalar(valve_angle);
    return s;
  }

  Step<Observation> step(const Action& action, const char* where) {
    const Action a = clip_action<num_joints>(action, where, joint_names());
    build(state_);  // from the exact record: the same steps follow from the same state
    const Physics& p = physics_;
    for (int j = 0; j < num_joints; ++j)
      p.servo[j]->setPositionTarget(btScalar(a[j] * joint_limit[j % 3]), btScalar(dt / servo_tau));
    for (int k = 0; k < substeps; ++k) {
      world_.step();
      // The screw tightens once turned far enough: from then on the motor holds it.
      if (!state_.engaged && p.valve->getJointPos(0) >= tightened) {
        state_.engaged = true;
        engage();
      }
    }
    physics_steps_ += substeps;
    for (int j = 0; j < num_joints; ++j) {
      state_.joint_position[j] = p.joint_position(j);
      state_.joint_velocity[j] = p.joint_velocity(j);
    }
    state_.valve_angle = p.valve->getJointPos(0);
    state_.valve_velocity = p.valve->getJointVel(0);
    record(viz::Recorder::Event::step);
    return {observe(), success() ? Scalar(1) : Scalar(0), false};
  }

  static const std::array<const char*, num_joints>& joint_names() {
    static const std::array<const char*, num_joints> names{
        "finger 0 abduction", "finger 0 proximal flexion", "finger 0 distal flexion",
        "finger 1 abduction", "finger 1 proximal flexion", "finger 1 distal flexion",
        "finger 2 abduction", "finger 2 proximal flexion", "finger 2 distal flexion"};
    return names;
  }

  // ---- physics -----------------------------------------------------------------------------
  // Shapes, world_, build() and Physics: the pattern of every bundled world (see
  // lirf/envs/bullet/world.hpp).
  // The valve rebuilds at the start of every control step, so solver warm starting carries
  // nothing from one control step to the next and stays on (Bullet's default).
  static bullet::WorldConfig physics_config() {
    bullet::WorldConfig c;
    c.dynamics = bullet::Dynamics::multibody;
    c.warm_starting = true;
    return c;
  }
  static_assert(btScalar(dt) == bullet::dt, "the valve steps bullet::World at its own dt");

  // Collision shapes never change: made once per world object and shared by every rebuild.
  struct Shapes {
    btSphereShape bracket_link{btScalar(finger_radius)};
    btCapsuleShapeZ proximal_link{btScalar(finger_radius * 1.2), btScalar(proximal)};
    btCapsuleShapeZ distal_link{btScalar(finger_radius), btScalar(distal - finger_radius)};
    btBoxShape prong_x{btVector3(btScalar(prong_length), btScalar(prong_half_width), btScalar(prong_half_height))};
    btBoxShape prong_y{btVector3(btScalar(prong_half_width), btScalar(prong_length), btScalar(prong_half_height))};
    btCompoundShape valve{false, 2};
    Shapes() {
      // Two crossed bars make the four prongs.
      valve.addChildShape(btTransform::getIdentity(), &prong_x);
      valve.addChildShape(btTransform::getIdentity(), &prong_y);
    }
  };

  // What build() put into world_, valid until the next build().
  struct Physics {
    std::array<btMultiBody*, num_fingers> finger{};
    btMultiBody* valve = nullptr;
    std::array<btMultiBodyJointMotor*, num_joints> servo{};
    btMultiBodyJointMotor* valve_motor = nullptr;

    btScalar joint_position(int j) const { return finger[j / 3]->getJointPos(j % 3); }
    btScalar joint_velocity(int j) const { return finger[j / 3]->getJointVel(j % 3); }
  };

  // Rebuilds the Bullet world from `s`: the three fingers with their servos, then the valve
  // with its motor; `s` becomes state_.
  // Each finger is its own fixed-base btMultiBody (three 3-joint chains hanging from one rigid
  // plate are the same claw as one 9-joint tree): Bullet's multibody solver costs grow with
  // constraint rows times the body's degrees of freedom, so three small bodies cost less than
  // one large one.
  void build(const State& s) {
    world_.rebuild();
    state_ = s;
    physics_ = {};
    btMultiBodyDynamicsWorld& world = world_.multibody();
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_m;
    for (int f = 0; f < num_fingers; ++f) {
      std::array<btMultiBodyLinkCollider*, 3> colliders{};
      btMultiBody& mb = build_finger(f, colliders);
      for (int k = 0; k < 3; ++k) {
        mb.setJointPos(k, s.joint_position[3 * f + k]);
        mb.setJointVel(k, s.joint_velocity[3 * f + k]);
      }
      mb.updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
      world.addMultiBody(&mb);
      // The bracket touches nothing; it carries a collider only because Bullet files a joint
      // motor under its link's collider's simulation island, and skips it without one.
      world.addCollisionObject(colliders[0], btBroadphaseProxy::SensorTrigger, 0);
      for (int k : {1, 2})
        world.addCollisionObject(colliders[k], btBroadphaseProxy::DefaultFilter,
                                 btBroadphaseProxy::AllFilter);
      // Servos: target velocity (q* - q) / tau, clamped to max_speed, torque-limited.
      for (int k = 0; k < 3; ++k) {
        const int j = 3 * f + k;
        auto& servo = world_.own<btMultiBodyJointMotor>(&mb, k, btScalar(0),
                                                        btScalar(max_torque * dt));
        servo.setErp(1);
        servo.setRhsClamp(btScalar(max_speed));
        servo.setVelocityTarget(0, 1);
        servo.setPositionTarget(s.joint_position[j], btScalar(dt / servo_tau));
        world.addMultiBodyConstraint(&servo);
        physics_.servo[j] = &servo;
      }
    }
    btMultiBodyLinkCollider* collider = nullptr;
    btMultiBody& valve = build_valve(collider);
    valve.setJointPos(0, s.valve_angle);
    valve.setJointVel(0, s.valve_velocity);
    valve.updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
    world.addMultiBody(&valve);
    world.addCollisionObject(collider, btBroadphaseProxy::DefaultFilter,
                             btBroadphaseProxy::AllFilter);
    // Valve motor, disengaged: a zero-velocity target with a small impulse bound is friction.
    auto& motor = world_.own<btMultiBodyJointMotor>(&valve, 0, btScalar(0),
                                                    btScalar(valve_friction * dt));
    motor.setErp(1);
    motor.setVelocityTarget(0, 1);
    motor.setPositionTarget(0, 0);
    physics_.valve_motor = &motor;
    if (s.engaged) engage();
    world.addMultiBodyConstraint(&motor);
  }

  // Finger f, at angle phi around the valve axis: abduction about the radial axis (positive
  // swings the tip counter-clockwise), then two flexions about the tangential axis (positive
  // closes the finger towards the valve axis). At zero angles the finger hangs straight down.
  // Its link colliders go to `colliders`, not yet in the world.
  btMultiBody& build_finger(int f, std::array<btMultiBodyLinkCollider*, 3>& colliders) {
    Shapes& shapes = *shapes_;
    const btScalar m0 = btScalar(0.08), m1 = btScalar(0.08), m2 = btScalar(0.05);
    btVector3 proximal_inertia, distal_inertia;
    shapes.proximal_link.calculateLocalInertia(m1, proximal_inertia);
    shapes.distal_link.calculateLocalInertia(m2, distal_inertia);
    const btVector3 bracket_inertia(btScalar(2e-5), btScalar(2e-5), btScalar(2e-5));
    const double phi = std::numbers::pi / 2 + 2 * std::numbers::pi * f / num_fingers;
    const btVector3 radial(btScalar(std::cos(phi)), btScalar(std::sin(phi)), 0);
    const btVector3 tangential(-radial.y(), radial.x(), 0);
    const btVector3 down(0, 0, -1);
    // The fixed base stands for the plate; its centre of mass is on the valve axis.
    btMultiBody& mb = world_.own<btMultiBody>(3, btScalar(1), btVector3(1, 1, 1), true, false);
    physics_.finger[f] = &mb;
    const btVector3 mount = radial * btScalar(mount_radius) + btVector3(0, 0, btScalar(mount_height));
    mb.setupRevolute(0, m0, bracket_inertia, -1, btQuaternion::getIdentity(), radial, mount,
                     down * btScalar(bracket / 2), true);
    mb.setupRevolute(1, m1, proximal_inertia, 0, btQuaternion::getIdentity(), tangential,
                     down * btScalar(bracket / 2), down * btScalar(proximal / 2), true);
    mb.setupRevolute(2, m2, distal_inertia, 1, btQuaternion::getIdentity(), tangential,
                     down * btScalar(proximal / 2), down * btScalar(distal / 2), true);
    mb.finalizeMultiDof();
    btCollisionShape* link_shapes[3] = {&shapes.bracket_link, &shapes.proximal_link,
                                        &shapes.distal_link};
    for (int k = 0; k < 3; ++k) {
      auto& c = world_.own<btMultiBodyLinkCollider>(&mb, k);
      c.setCollisionShape(link_shapes[k]);
      c.setFriction(1);  // rubber fingertips
      c.setRestitution(0);
      mb.getLink(k).m_collider = &c;
      colliders[k] = &c;
    }
    return mb;
  }

  // The valve: one link turning about -z, so that its joint angle is the clockwise turn. Its
  // link collider goes to `collider`, not yet in the world.
  btMultiBody& build_valve(btMultiBodyLinkCollider*& collider) {
    Shapes& shapes = *shapes_;
    btMultiBody& valve = world_.own<btMultiBody>(1, btScalar(1), btVector3(1, 1, 1), true, false);
    physics_.valve = &valve;
    const btScalar mass = btScalar(0.15);
    btVector3 inertia;
    shapes.valve.calculateLocalInertia(mass, inertia);
    valve.setupRevolute(0, mass, inertia, -1, btQuaternion::getIdentity(), btVector3(0, 0, -1),
                        btVector3(0, 0, btScalar(valve_height)), btVector3(0, 0, 0), true);
    valve.finalizeMultiDof();
    auto& c = world_.own<btMultiBodyLinkCollider>(&valve, 0);
    c.setCollisionShape(&shapes.valve);
    c.setFriction(1);
    c.setRestitution(0);
    valve.getLink(0).m_collider = &c;
    collider = &c;
    return valve;
  }

  // The motor engages: hold the tightened angle, with up to lock_torque.
  void engage() {
    btMultiBodyJointMotor& motor = *physics_.valve_motor;
    motor.setPositionTarget(btScalar(tightened), btScalar(0.2));
    motor.setVelocityTarget(0, 1);
    motor.setMaxAppliedImpulse(btScalar(lock_torque * dt));
  }

  std::unique_ptr<Shapes> shapes_ = std::make_unique<Shapes>();  // outlives world_'s bodies
  bullet::World world_{physics_config()};
  Physics physics_;
  viz::Recorder* recorder_ = nullptr;  // not owned
  State state_;  // the whole instance as of the last build or control step
  long long physics_steps_ = 0;
};

static_assert(InteractiveEnvironment<ScrewValve>);
static_assert(std::same_as<ProbeOf<ScrewValve>, ScrewValve::Probe>);

}  // namespace lirf::envs
