#pragma once
// Door locking (the paper's Sec. 5 and appendix "Environment Details"), in Bullet.
//
// A door leaf hangs on a vertical hinge in a frame whose position is random. On its front sits
// a symmetric four-arm cross knob on an axle; behind the leaf, occluded, the axle carries the
// latch bolt. The latch turns freely (no limits, so it can be over-turned) against light
// friction, so it stays where it was turned. Latch angle θ: 0° points out of the door towards
// the frame (the free edge), 90° points up. The door is locked when it is closed and
// θ ∈ (−40°, 40°); the bolt then holds it shut (the hinge limit switches to "closed").
// The knob looks the same every 90°, so a single observation cannot tell a locked door from
// a closed one whose latch is off by 90°: the state aliasing LIRF is about.
//
// The robot is a hand: a dynamic sphere driven by force-limited velocity servos (never
// teleported, so pushes and pulls are real contact and constraint forces), with a roll joint
// and a grip. Gripping near the knob or the extra pull handle grasps it (a point-to-point
// constraint; on the knob also a gear that makes the knob turn with the hand's roll).
//
// DoorLock: success = locked (hidden). DoorClose: success = door closed (fully observed, the
// paper's appendix control task). Both share everything else.
//
// Control: physics at 240 Hz, 12 physics steps per control step (20 Hz). These numbers are
// chosen for learnability within the main job's SAC budget: the hand moves up to 4 cm per
// control step (max_speed × control_dt), so a few steps bring it from its start to the knob; a
// grasped knob turns up to 34° per step (max_roll_rate × control_dt), so locking from 90-180°
// takes a handful of steps and overshooting the ±40° window is easy. An episode is 50 control
// steps, a few times what the scripted expert needs: a short horizon makes LIRF's terminal
// reward (Eq. 2) come often enough for SAC to find it. The probe gets as many, far more than a
// grip and a pull need. What the expert and the scripted probe achieve: docs/worlds.md, 'Door
// lock and door close'.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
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
#include "lirf/envs/bullet/door/state.hpp"
#include "lirf/envs/bullet/replay.hpp"
#include "lirf/envs/bullet/world.hpp"
#include "lirf/viz/recording.hpp"

namespace lirf::envs {

// Numbers shared by the worlds, the probe, the expert and the scripted probe.
// World frame: z up; the robot stands at −y and faces the door (+y).
struct DoorSpec {
  // -- control --------------------------------------------------------------------------------
  static constexpr int substeps = 12;                                    // 240 Hz / 12 = 20 Hz
  static constexpr btScalar control_dt = substeps * bullet::dt;          // 0.05 s
  static constexpr btScalar max_speed = btScalar(0.8);                   // m/s, action ±1
  static constexpr btScalar max_roll_rate = btScalar(12.0);              // rad/s, action ±1
  static constexpr btScalar max_force = 80;                              // N per axis
  static constexpr btScalar max_torque = btScalar(0.5);                  // N·m, wrist roll
  static constexpr btScalar servo_rate = 200;                            // 1/s servo bandwidth
  static constexpr btScalar wall_rate = 20;                              // 1/s workspace wall
  static constexpr btScalar reach = btScalar(0.08);                      // m, grasp distance
  // Workspace of the hand centre (world): in front of the door plane.
  static constexpr btScalar work_lo[3] = {btScalar(-0.40), btScalar(-0.50), btScalar(-0.30)};
  static constexpr btScalar work_hi[3] = {btScalar(0.40), btScalar(0.00), btScalar(0.30)};
  // -- hand -----------------------------------------------------------------------------------
  static constexpr btScalar hand_radius = btScalar(0.03);
  static constexpr btScalar hand_mass = 1;
  static constexpr btScalar hand_start[3] = {btScalar(-0.15), btScalar(-0.35), 0};  // world
  static constexpr btScalar hand_jitter = btScalar(0.02);
  // -- door -----------------------------------------------------------------------------------
  static constexpr btScalar leaf_half[3] = {btScalar(0.15), btScalar(0.015), btScalar(0.225)};
  static constexpr btScalar leaf_mass = 2;
  static constexpr btScalar door_friction = btScalar(0.4);               // N·m at the hinge
  // A door stop just past the widest start, so that no door is flung wider than pi_T^0's
  // outcomes (which the IRF trained on): a pi_T that flung the door against a wider stop found
  // a state where the learned probe shut the door and D(o*) read "locked" (see
  // docs/results/door_locking.md, '2026-12-12: the refreshed probe, TimeFeature,
  // door_manual_irf').
  static constexpr btScalar max_opening = btScalar(75 * std::numbers::pi / 180);
  static constexpr btScalar closed_angle = btScalar(2 * std::numbers::pi / 180);
  static constexpr btScalar lock_slack = btScalar(0.5 * std::numbers::pi / 180);
  static constexpr btScalar lock_window = btScalar(40 * std::numbers::pi / 180);
  // Knob centre and pull-handle grip point in the leaf's frame (front face is at −y).
  static constexpr btScalar knob_offset[3] = {btScalar(0.09), btScalar(-0.065), 0};
  static constexpr btScalar handle_offset[3] = {btScalar(0.09), btScalar(-0.065),
                                                btScalar(0.14)};
  static constexpr btScalar knob_mass = btScalar(0.05);
  static constexpr btScalar latch_friction = btScalar(0.02);             // N·m on the axle
  // -- randomisation --------------------------------------------------------------------------
  static constexpr btScalar frame_range[3] = {btScalar(0.08), btScalar(0.02), btScalar(0.05)};
  static constexpr double open_lo = 10 * std::numbers::pi / 180;         // initial opening
  static constexpr double open_hi = 70 * std::numbers::pi / 180;
  static constexpr double latch_lo = 90 * std::numbers::pi / 180;        // initial latch
  static constexpr double latch_hi = 180 * std::numbers::pi / 180;

  // The hinge line's point at the height of the frame centre (world): the leaf's left edge.
  static btVector3 hinge_point(const btVector3& frame) {
    return frame + btVector3(-leaf_half[0], 0, 0);
  }
};

enum class DoorGoal { lock, close };

template <DoorGoal Goal>
class Door : public DoorSpec {
 public:
  static constexpr const char* name = Goal == DoorGoal::lock ? "DoorLock" : "DoorClose";
  // Task observation (the probe's differs only in 12-14):
  //  0-2  hand position (world)      3-4  sin, cos of hand roll     5 grip (last command)
  //  6    holding something (0/1)    7    door opening φ (rad)      8 door closed (0/1)
  //  9-11 frame position (world)     12-14 knob position (world)
  //  15-16 sin 4θ, cos 4θ of the knob: the cross looks the same every 90°.
  using Observation = Vec<17>;
  // Hand action in [−1, 1]: velocity x, y, z (×0.8 m/s), roll rate (×12 rad/s), grip
  // (> 0 grasps the knob or handle within reach, < 0 releases, 0 keeps).
  using Action = Vec<5>;
  static constexpr int horizon = 50;

  using State = DoorState;

  // The IRF POMDP's view: the same world and hand, a shorter horizon, and the pull handle's
  // position in place of the knob's. reset() moves only the robot.
  class Probe {
   public:
    using Observation = Vec<17>;
    using Action = Vec<5>;
    static constexpr int horizon = 50;
    explicit Probe(Door& world) : world_(&world) {}
    Observation reset(Rng& rng) {
      world_->reset_robot(rng);
      world_->record(viz::Recorder::Event::probe_reset);
      return observe();
    }
    // The IRF's reward comes from the classifier, not from the world: reward 0. The probe's
    // grip takes the fixed pull handle only, never the knob: the paper gives its IRF policy an
    // extra handle "so that it will not affect the state of the latch" (appendix), and a probe
    // that could turn the knob learned, once refreshed on pi_T's outcomes, to unlock some
    // locked doors before pulling (docs/results/door_locking.md, "The probe grips the handle only").
    Step<Observation> step(const Action& a) {
      world_->drive(checked(a, probe_step_where), Grippable::handle);
      world_->record(viz::Recorder::Event::step);
      return {observe(), 0, false};
    }
    // Entries 15-16 (the cross's sin 4θ, cos 4θ) read 0: the probe's job is to find out by
    // pulling, and a probe that sees the latch learns to skip the pull wherever N holds few
    // doors that look like that, which is exactly where the task policy's outcomes go next
    // (see docs/results/door_locking.md, '2026-12-13: the probe no longer sees the cross; least
    // D; time-aware task policy').
    Observation observe() const {
      Observation o = world_->observe_with(world_->handle_point());
      o[15] = 0;
      o[16] = 0;
      return o;
    }
    Door& world() const { return *world_; }

   private:
    Door* world_;
  };

  Door() { restore(default_state()); }
  Door(const Door&) = delete;
  Door& operator=(const Door&) = delete;
  Door(Door&&) = default;
  Door& operator=(Door&&) = default;

  // New instance: random frame position, door open φ ∈ [10°, 70°], latch θ ∈ (90°, 180°),
  // hand near its start pose, nothing grasped.
  Observation reset(Rng& rng) {
    const btVector3 frame = random_frame(rng);
    const double phi = rng.uniform(open_lo, open_hi);
    const double theta = rng.uniform(latch_lo, latch_hi);
    const btVector3 hand = jittered_start(rng);
    restore(make_state(frame, phi, theta, hand, 0, 0, false));
    record(viz::Recorder::Event::reset);
    return observe();
  }

  Step<Observation> step(const Action& a) {
    drive(checked(a, step_where));
    record(viz::Recorder::Event::step);
    return {observe(), success() ? Scalar(1) : Scalar(0), false};
  }

  // A task episode from the world as it is (lirf::resume: LIRF+Verify's re-perform). The probe
  // started its robot at the pull handle and left it there; the task robot comes back at its own
  // start pose, as after reset(), jittered, releasing any grasp. The door, its motion and the
  // latch stay as they are. Resumed with the hand wherever the probe left it, a state it never
  // trained from, the learned pi_T mostly stood still (see docs/results/door_locking.md,
  // '2026-12-13: Verify hands the world back to the task robot').
  Observation resume(Rng& rng) {
    State s = state();
    s.hand = bullet::at_rest(btTransform(btMatrix3x3::getIdentity(), jittered_start(rng)));
    s.grasp = DoorGrasp::none;
    s.grasp_pivot = {};
    s.grip = 0;
    restore(s);
    record(viz::Recorder::Event::resume);
    return observe();
  }

  Observation observe() const { return observe_with(physics_.knob->getCenterOfMassPosition()); }

  // What the success classifier D judges: the scene without the robot — door angle, closed
  // flag, frame position, knob position and sin/cos 4θ (observation entries 7–16). The hand is
  // left out because where the robot happens to be says nothing about the door; judging it
  // would make D(o*) depend on where the probe leaves the hand.
  using Frame = Vec<10>;
  Frame frame() const { return observe().template tail<10>(); }

  State state() const {
    State s;
    s.frame = frame_;
    s.leaf = bullet::capture(*physics_.leaf);
    s.knob = bullet::capture(*physics_.knob);
    s.hand = bullet::capture(*physics_.hand);
    s.grasp = grasp_;
    s.grasp_pivot = grasp_pivot_;
    s.locked = locked_;
    s.grip = grip_;
    return s;
  }

  // Rebuilds the world from `s`. The lock follows the latch: a stored lock whose latch is out
  // of the window is released, a closed door with the latch in the window locks.
  Observation restore(const State& s) {
    validate(s);
    frame_ = s.frame;
    grasp_ = DoorGrasp::none;
    grip_ = s.grip;
    build(s);
    if (s.grasp != DoorGrasp::none) attach(s.grasp, bullet::to_vector(s.grasp_pivot));
    set_lock(s.locked);
    update_lock();
    return observe();
  }

  bool success() const {
    if constexpr (Goal == DoorGoal::lock) return locked_;
    else return door_closed();
  }

  // A random successful instance, the user's actionable positive example: a closed door
  // anywhere in the frame range, latch anywhere in (−40°, 40°) (DoorClose: anywhere), the
  // hand released somewhere in front of the door.
  State sample_success(Rng& rng) {
    const btVector3 frame = random_frame(rng);
    const double phi = rng.uniform(0.0, double(lock_slack));  // a pulled locked door sits at the slack
    const double theta = Goal == DoorGoal::lock
                             ? rng.uniform(-0.999, 0.999) * lock_window
                             : rng.uniform(-std::numbers::pi, std::numbers::pi);
    btVector3 hand(frame.x() + btScalar(rng.uniform(-0.2, 0.2)),
                   frame.y() + btScalar(rng.uniform(-0.30, -0.07)),
                   frame.z() + btScalar(rng.uniform(-0.15, 0.15)));
    const double roll = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const btScalar grip = btScalar(rng.uniform(-1.0, 0.0));
    const bool locked = std::abs(theta) < lock_window;
    return make_state(frame, phi, theta, hand, roll, grip, locked);
  }

  Probe probe() { return Probe(*this); }

  // An external force (N, world) on the pull handle during the next control step only: a test
  // load ("does the bolt hold 400 N?"), not part of the state.
  void load_handle(const Vec<3>& force) {
    for (int i = 0; i < 3; ++i) require_finite(force[i], name, "handle load");
    handle_load_ = {btScalar(force[0]), btScalar(force[1]), btScalar(force[2])};
  }

  // ---- replay recording (lirf/viz/recording.hpp) ----------------------------------------------
  // The parts drawn: the frame's posts, a floor, the leaf with its pull handle, the cross knob,
  // the latch bolt behind the leaf (marked: no observation shows it) and the hand.
  std::vector<viz::BodyShape> replay_shapes() const {
    const std::array<double, 3> post{0.45, 0.45, 0.48}, wood{0.72, 0.52, 0.32}, brass{0.9, 0.7, 0.15};
    const double h = leaf_half[2];
    return {viz::box("frame, hinge side", {0.02, 0.02, h}, post),
            viz::box("frame, latch side", {0.02, 0.02, h}, post),
            viz::box("floor", {0.5, 0.45, 0.01}, {0.86, 0.86, 0.83}),
            viz::box("door leaf", {leaf_half[0], leaf_half[1], h}, wood),
            viz::box("pull handle", {0.01, 0.025, 0.03}, {0.25, 0.25, 0.28}),
            viz::box("knob (cross, one arm)", {0.04, 0.008, 0.008}, brass),
            viz::box("knob (cross, other arm)", {0.008, 0.008, 0.04}, brass),
            viz::marked(viz::box("latch bolt", {0.045, 0.008, 0.012}, {0.85, 0.15, 0.15}),
                        "behind the leaf, seen by no observation: the door is locked when it is closed and "
                        "the bolt points at the latch side within 40 degrees"),
            viz::sphere("hand", hand_radius, {0.2, 0.45, 0.9})};
  }
  void replay_poses(std::span<viz::Pose> out) const {
    const btTransform identity = btTransform::getIdentity();
    const btVector3 hinge = hinge_point(bullet::to_vector(frame_));
    const btTransform& leaf = physics_.leaf->getCenterOfMassTransform();
    const btTransform& knob = physics_.knob->getCenterOfMassTransform();
    const btVector3 floor(0, btScalar(-0.2), hinge.z() - leaf_half[2] - btScalar(0.03));
    out[0] = bullet::to_pose(physics_.frame->getCenterOfMassTransform());
    out[1] = bullet::to_pose(btTransform(identity.getBasis(), hinge + btVector3(2 * leaf_half[0] + btScalar(0.025), 0, 0)));
    out[2] = bullet::to_pose(btTransform(identity.getBasis(), floor));
    out[3] = bullet::to_pose(leaf);
    out[4] = bullet::to_pose(leaf * btTransform(identity.getBasis(),
                                                btVector3(handle_offset[0], -leaf_half[1] - btScalar(0.025), handle_offset[2])));
    out[5] = out[6] = bullet::to_pose(knob);
    // The knob's local y is the leaf's normal: the bolt sits behind the leaf, along the knob's x.
    out[7] = bullet::to_pose(knob * btTransform(identity.getBasis(), btVector3(btScalar(0.045), btScalar(0.088), 0)));
    out[8] = bullet::to_pose(physics_.hand->getCenterOfMassTransform());
  }
  // Records every later step into `r` (nullptr: none); the world's name and parts first.
  void attach(viz::Recorder* r) {
    recorder_ = r;
    if (r) r->describe(name, replay_shapes());
  }

  // ---- ground truth, for experts, tests and evaluation only --------------------------------
  double door_angle() const { return door_angle_; }
  double latch_angle() const { return latch_angle_; }  // (−π, π]
  bool locked() const { return locked_; }
  bool door_closed() const { return door_angle_ < closed_angle; }
  DoorGrasp grasp() const { return grasp_; }
  Vec<3> hand_position() const { return to_vec(physics_.hand->getCenterOfMassPosition()); }
  Vec<3> knob_position() const { return to_vec(physics_.knob->getCenterOfMassPosition()); }
  Vec<3> handle_position() const { return to_vec(handle_point()); }
  Vec<3> frame_position() const { return to_vec(bullet::to_vector(frame_)); }

  // A state from generalised coordinates: frame centre, opening φ, latch θ, hand centre and
  // roll, at rest, nothing grasped.
  static State make_state(const btVector3& frame, double phi, double theta, const btVector3& hand,
                          double roll, btScalar grip, bool locked) {
    State s;
    s.frame = bullet::to_array(frame);
    const btTransform leaf = leaf_pose(frame, phi);
    s.leaf = bullet::at_rest(leaf);
    s.knob = bullet::at_rest(leaf * btTransform(about_front(theta), vec(knob_offset)));
    s.hand = bullet::at_rest(btTransform(about_front(roll), hand));
    s.grip = grip;
    s.locked = locked;
    return s;
  }

 private:
  // ---- geometry ----------------------------------------------------------------------------
  static btVector3 vec(const btScalar (&v)[3]) { return {v[0], v[1], v[2]}; }
  static Vec<3> to_vec(const btVector3& v) { return {Scalar(v.x()), Scalar(v.y()), Scalar(v.z())}; }

  // Rotation by `angle` about −y (the door's front normal when closed): counter-clockwise as
  // the robot sees it, taking +x (0°) to +z (90°). Latch and hand roll use it.
  static btMatrix3x3 about_front(double angle) {
    const btScalar c = btScalar(std::cos(angle)), s = btScalar(std::sin(angle));
    return btMatrix3x3(c, 0, -s, 0, 1, 0, s, 0, c);
  }
  static btTransform leaf_pose(const btVector3& frame, double phi) {
    const btScalar c = btScalar(std::cos(phi)), s = btScalar(std::sin(phi));
    const btMatrix3x3 opening(c, s, 0, -s, c, 0, 0, 0, 1);  // about −z by φ
    const btVector3 hinge = hinge_point(frame);
    return btTransform(opening, hinge + opening * btVector3(leaf_half[0], 0, 0));
  }
  // Hinge frames. Bullet's hinge angle is the rotation of body A relative to body B about the
  // frames' z axis, so z points opposite to the way B turns: door z = +z (the leaf turns about
  // −z to open towards the robot), knob z = +y of the leaf (the latch turns about −y).
  static btMatrix3x3 door_axes() { return btMatrix3x3::getIdentity(); }
  static btMatrix3x3 knob_axes() { return btMatrix3x3(1, 0, 0, 0, 0, 1, 0, -1, 0); }

  static State default_state() {
    return make_state(btVector3(0, 0, 0), 0.7, 2.3, vec(hand_start), 0, 0, false);
  }
  static btVector3 random_frame(Rng& rng) {
    btVector3 f(0, 0, 0);
    for (int i = 0; i < 3; ++i) f[i] = btScalar(rng.uniform(-frame_range[i], frame_range[i]));
    return f;
  }
  static btVector3 jittered_start(Rng& rng) {
    btVector3 p = vec(hand_start);
    for (int i = 0; i < 3; ++i) p[i] += btScalar(rng.uniform(-hand_jitter, hand_jitter));
    return p;
  }

  // ---- input checks ------------------------------------------------------------------------
  static constexpr const char* step_where = Goal == DoorGoal::lock ? "DoorLock::step"
                                                                   : "DoorClose::step";
  static constexpr const char* probe_step_where =
      Goal == DoorGoal::lock ? "DoorLock::Probe::step" : "DoorClose::Probe::step";
  static Action checked(const Action& a, const char* where) {
    return clip_action<5>(a, where, {"x", "y", "z", "roll", "grip"});
  }
  static void validate(const State& s) {
    const std::string where = std::string(name) + "::restore";
    for (btScalar v : s.frame)
      if (!std::isfinite(v)) throw Error(where, "frame position must be finite", to_text(v));
    bullet::require_finite(s.leaf, where.c_str(), "leaf");
    bullet::require_finite(s.knob, where.c_str(), "knob");
    bullet::require_finite(s.hand, where.c_str(), "hand");
    for (btScalar v : s.grasp_pivot)
      if (!std::isfinite(v)) throw Error(where, "grasp pivot must be finite", to_text(v));
    if (s.grasp != DoorGrasp::none && s.grasp != DoorGrasp::knob && s.grasp != DoorGrasp::handle)
      throw Error(where, "unknown grasp", to_text(int(s.grasp)));
    if (!(s.grip >= -1 && s.grip <= 1))
      throw Error(where, "grip must be in [-1, 1]", to_text(s.grip));
  }

  // ---- physics -----------------------------------------------------------------------------
  // Shapes, world_, build() and Physics: the pattern of every bundled world (see
  // lirf/envs/bullet/world.hpp).
  // The door keeps its world between control steps (drive() drops cached contacts at each
  // boundary instead), so solver warm starting, which would carry impulses from one control step
  // to the next, stays off.
  static bullet::WorldConfig physics_config() { return {}; }

  // Collision shapes never change: made once per world object and shared by every rebuild.
  struct Shapes {
    btBoxShape post{btVector3(btScalar(0.02), btScalar(0.02), leaf_half[2])};
    btBoxShape leaf{vec(leaf_half)};
    btBoxShape knob{btVector3(btScalar(0.04), btScalar(0.01), btScalar(0.04))};
    btSphereShape hand{hand_radius};
  };

  // What build() put into world_, valid until the next build().
  struct Physics {
    btRigidBody* frame = nullptr;
    btRigidBody* leaf = nullptr;
    btRigidBody* knob = nullptr;
    btRigidBody* hand = nullptr;
    btHingeConstraint* door_hinge = nullptr;
    btHingeConstraint* knob_hinge = nullptr;
    btPoint2PointConstraint* knob_grip = nullptr;
    btPoint2PointConstraint* handle_grip = nullptr;
    btGearConstraint* knob_gear = nullptr;
    btScalar hand_inertia = 1;  // about the roll axis
  };

  // Collision groups: the hand touches only the leaf. The knob, the handle and the frame have
  // no collision geometry to snag on (the knob's box only gives it mass and inertia).
  static constexpr int hand_group = 1 << 6, leaf_group = 1 << 7;

  // Rebuilds the Bullet world with the bodies of `s`, nothing grasped. frame_ must be set.
  void build(const State& s) {
    world_.rebuild();
    Physics& p = physics_;
    Shapes& shapes = *shapes_;
    bullet::BodyOptions none;
    none.group = 0;
    none.mask = 0;
    p.frame = &world_.add_body(shapes.post, 0, btTransform(btMatrix3x3::getIdentity(),
                                                           hinge_point(bullet::to_vector(frame_))),
                               none);

    bullet::BodyOptions leaf_options;
    leaf_options.group = leaf_group;
    leaf_options.mask = hand_group;
    p.leaf = &world_.add_body(shapes.leaf, leaf_mass, s.leaf, leaf_options);

    p.knob = &world_.add_body(shapes.knob, knob_mass, s.knob, none);

    bullet::BodyOptions hand_options;
    hand_options.group = hand_group;
    hand_options.mask = leaf_group;
    hand_options.gravity = false;  // gravity-compensated arm
    p.hand = &world_.add_body(shapes.hand, hand_mass, s.hand, hand_options);
    p.hand->setAngularFactor(btVector3(0, 1, 0));  // the wrist only rolls (about world y)
    p.hand_inertia = btScalar(1) / p.hand->getInvInertiaDiagLocal().y();

    // Door hinge on the frame post, with friction (an impulse-limited motor at rest).
    const btTransform frame_to_hinge(door_axes(), btVector3(0, 0, 0));
    const btTransform leaf_to_hinge(door_axes(), btVector3(-leaf_half[0], 0, 0));
    p.door_hinge = &world_.add_constraint<btHingeConstraint>(true, *p.frame, *p.leaf,
                                                             frame_to_hinge, leaf_to_hinge);
    p.door_hinge->enableAngularMotor(true, 0, door_friction * bullet::dt);
    // Knob axle through the leaf: no limits, light friction.
    const btTransform leaf_to_axle(knob_axes(), vec(knob_offset));
    const btTransform knob_to_axle(knob_axes(), btVector3(0, 0, 0));
    p.knob_hinge = &world_.add_constraint<btHingeConstraint>(true, *p.leaf, *p.knob, leaf_to_axle,
                                                             knob_to_axle);
    p.knob_hinge->enableAngularMotor(true, 0, latch_friction * bullet::dt);

    // Grasp constraints exist from the start and enter the world only while grasping.
    const btVector3 origin(0, 0, 0);
    p.knob_grip = &world_.make_constraint<btPoint2PointConstraint>(*p.hand, *p.knob, origin, origin);
    p.handle_grip =
        &world_.make_constraint<btPoint2PointConstraint>(*p.hand, *p.leaf, origin, origin);
    // The knob turns with the wrist: equal rates about the hand's and the knob's roll axes.
    p.knob_gear = &world_.make_constraint<btGearConstraint>(*p.hand, *p.knob, btVector3(0, -1, 0),
                                                            btVector3(0, -1, 0), btScalar(-1));
  }

  // ---- the hand ----------------------------------------------------------------------------
  // One control step: grasp/release, then 12 physics steps of servoing. Contacts cached from
  // the previous step are dropped first, so the world at a control-step boundary equals one
  // rebuilt from state(): replaying from a restored state retraces the original trajectory.
  // What a grip may take: the task robot either part within reach, the probe the handle alone.
  enum class Grippable { knob_or_handle, handle };

  void drive(const Action& u, Grippable grippable = Grippable::knob_or_handle) {
    world_.forget_contacts();
    update_grasp(u[4], grippable);
    grip_ = u[4];
    const btVector3 velocity(u[0] * max_speed, u[1] * max_speed, u[2] * max_speed);
    const btScalar roll_rate = u[3] * max_roll_rate;
    for (int k = 0; k < substeps; ++k) {
      servo(velocity, roll_rate);
      if (handle_load_ != std::array<btScalar, 3>{})
        physics_.leaf->applyForce(bullet::to_vector(handle_load_),
                                  handle_point() - physics_.leaf->getCenterOfMassPosition());
      world_.step();
      update_lock();
    }
    handle_load_ = {};
  }

  // Velocity servos with force limits; a soft wall keeps the hand in its workspace.
  void servo(const btVector3& velocity, btScalar roll_rate) {
    const btVector3& p = physics_.hand->getCenterOfMassPosition();
    const btVector3& v = physics_.hand->getLinearVelocity();
    btVector3 force;
    for (int i = 0; i < 3; ++i) {
      const btScalar wanted =
          std::clamp(velocity[i], (work_lo[i] - p[i]) * wall_rate, (work_hi[i] - p[i]) * wall_rate);
      force[i] = std::clamp(hand_mass * servo_rate * (wanted - v[i]), -max_force, max_force);
    }
    physics_.hand->applyCentralForce(force);
    const btScalar roll_now = -physics_.hand->getAngularVelocity().y();
    const btScalar torque = std::clamp(physics_.hand_inertia * servo_rate * (roll_rate - roll_now),
                                       -max_torque, max_torque);
    physics_.hand->applyTorque(btVector3(0, -torque, 0));
  }

  void update_grasp(Scalar grip, Grippable grippable) {
    if (grip > 0 && grasp_ == DoorGrasp::none) {
      const btVector3& p = physics_.hand->getCenterOfMassPosition();
      const btScalar to_knob = grippable == Grippable::handle
                                   ? std::numeric_limits<btScalar>::infinity()
                                   : p.distance(physics_.knob->getCenterOfMassPosition());
      const btScalar to_handle = p.distance(handle_point());
      if (std::min(to_knob, to_handle) > reach) return;
      // Hold the part at the depth (along the leaf normal) where the hand caught it, so that
      // closing the fingers does not tug the door open or shut.
      if (to_knob <= to_handle) {
        const btVector3 local = physics_.knob->getCenterOfMassTransform().invXform(p);
        attach(DoorGrasp::knob, btVector3(0, local.y(), 0));
      } else {
        const btVector3 local = physics_.leaf->getCenterOfMassTransform().invXform(p);
        attach(DoorGrasp::handle, btVector3(handle_offset[0], local.y(), handle_offset[2]));
      }
    } else if (grip < 0 && grasp_ != DoorGrasp::none) {
      release();
    }
  }
  void attach(DoorGrasp part, const btVector3& pivot) {
    grasp_ = part;
    grasp_pivot_ = bullet::to_array(pivot);
    if (part == DoorGrasp::knob) {
      physics_.knob_grip->setPivotB(pivot);
      world_.add(*physics_.knob_grip);
      world_.add(*physics_.knob_gear);
    } else {
      physics_.handle_grip->setPivotB(pivot);
      world_.add(*physics_.handle_grip);
    }
  }
  void release() {  // most recent constraint first (see bullet::World::add)
    if (grasp_ == DoorGrasp::knob) {
      world_.remove(*physics_.knob_gear);
      world_.remove(*physics_.knob_grip);
    } else {
      world_.remove(*physics_.handle_grip);
    }
    grasp_ = DoorGrasp::none;
    grasp_pivot_ = {};
  }

  // ---- the lock ----------------------------------------------------------------------------
  // The bolt engages when the door is closed and the latch is in the window, and holds the
  // door until the latch leaves the window (hysteresis: a hard pull that flexes the locked
  // door past the "closed" angle does not unlock it).
  void update_lock() {
    const Physics& p = physics_;
    door_angle_ = p.door_hinge->getHingeAngle(p.frame->getCenterOfMassTransform(),
                                              p.leaf->getCenterOfMassTransform());
    latch_angle_ = p.knob_hinge->getHingeAngle(p.leaf->getCenterOfMassTransform(),
                                               p.knob->getCenterOfMassTransform());
    const bool in_window = std::abs(latch_angle_) < lock_window;
    if (!locked_ && in_window && door_angle_ < closed_angle) set_lock(true);
    else if (locked_ && !in_window) set_lock(false);
  }
  void set_lock(bool on) {
    locked_ = on;
    // Relaxation 0: the stop does not bounce.
    physics_.door_hinge->setLimit(0, on ? lock_slack : max_opening, btScalar(0.9), btScalar(0.3),
                                  0);
  }

  // ---- observation -------------------------------------------------------------------------
  btVector3 handle_point() const {
    return physics_.leaf->getCenterOfMassTransform() * vec(handle_offset);
  }

  // sin 4θ, cos 4θ of the cross, computed so that the four arms are treated alike: the arm
  // pointing most towards the free edge is picked from the exact set {±x, ±z} of the knob's
  // axes in the leaf's frame. A latch turned by exactly 90° gives the same bits.
  std::array<double, 2> cross_appearance() const {
    const btMatrix3x3& leaf = physics_.leaf->getCenterOfMassTransform().getBasis();
    const btMatrix3x3& knob = physics_.knob->getCenterOfMassTransform().getBasis();
    auto in_leaf = [&](int column) {  // (along the leaf's x, along its z)
      const btVector3 axis = knob.getColumn(column);
      return std::array<double, 2>{double(leaf.getColumn(0).dot(axis)),
                                   double(leaf.getColumn(2).dot(axis))};
    };
    const std::array<double, 2> x = in_leaf(0), z = in_leaf(2);
    const std::array<std::array<double, 2>, 4> arms = {
        {x, z, {-x[0], -x[1]}, {-z[0], -z[1]}}};
    std::array<double, 2> arm = arms[0];
    for (const auto& a : arms)
      if (a[0] > arm[0] || (a[0] == arm[0] && a[1] > arm[1])) arm = a;
    const double c2 = arm[0] * arm[0], s2 = arm[1] * arm[1], n2 = c2 + s2;
    const double cos4 = ((c2 - s2) * (c2 - s2) - 4 * c2 * s2) / (n2 * n2);
    const double sin4 = 4 * arm[0] * arm[1] * (c2 - s2) / (n2 * n2);
    return {sin4, cos4};
  }

  Observation observe_with(const btVector3& part) const {
    Observation o;
    const btTransform& hand = physics_.hand->getCenterOfMassTransform();
    for (int i = 0; i < 3; ++i) o[i] = Scalar(hand.getOrigin()[i]);
    o[3] = Scalar(hand.getBasis()[2][0]);  // sin roll
    o[4] = Scalar(hand.getBasis()[0][0]);  // cos roll
    o[5] = Scalar(grip_);
    o[6] = grasp_ == DoorGrasp::none ? Scalar(0) : Scalar(1);
    o[7] = Scalar(door_angle_);
    o[8] = door_closed() ? Scalar(1) : Scalar(0);
    for (int i = 0; i < 3; ++i) o[9 + i] = Scalar(frame_[i]);
    for (int i = 0; i < 3; ++i) o[12 + i] = Scalar(part[i]);
    const auto [sin4, cos4] = cross_appearance();
    o[15] = Scalar(sin4);
    o[16] = Scalar(cos4);
    return o;
  }

  // The probe's robot starts just in front of the pull handle (slightly jittered, within grasp
  // reach), releasing any grasp; the door, its motion and the latch stay as they are. Starting
  // at the handle keeps the IRF's exploration short: what it must learn is to grip and pull.
  void reset_robot(Rng& rng) {
    State s = state();
    btVector3 start = handle_point() + btVector3(btScalar(rng.uniform(-0.01, 0.01)), btScalar(-0.02),
                                                 btScalar(rng.uniform(-0.01, 0.01)));
    for (int i = 0; i < 3; ++i) start[i] = std::clamp(start[i], work_lo[i], work_hi[i]);
    s.hand = bullet::at_rest(btTransform(btMatrix3x3::getIdentity(), start));
    s.grasp = DoorGrasp::none;
    s.grasp_pivot = {};
    s.grip = 0;
    restore(s);
  }

  void record(viz::Recorder::Event e) const {
    if (recorder_) [[unlikely]] recorder_->record(e, *this);
  }

  std::unique_ptr<Shapes> shapes_ = std::make_unique<Shapes>();  // outlives world_'s bodies
  bullet::World world_{physics_config()};
  Physics physics_;
  viz::Recorder* recorder_ = nullptr;  // not owned
  std::array<btScalar, 3> frame_{};
  std::array<btScalar, 3> handle_load_{};
  DoorGrasp grasp_ = DoorGrasp::none;
  std::array<btScalar, 3> grasp_pivot_{};
  bool locked_ = false;
  btScalar grip_ = 0;
  double door_angle_ = 0, latch_angle_ = 0;
};

using DoorLock = Door<DoorGoal::lock>;
using DoorClose = Door<DoorGoal::close>;

static_assert(InteractiveEnvironment<DoorLock>);
static_assert(InteractiveEnvironment<DoorClose>);

}  // namespace lirf::envs
