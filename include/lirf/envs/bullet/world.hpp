#pragma once
// Shared Bullet plumbing for lirf's bundled worlds.
//
// bullet::World owns one Bullet dynamics world and every object put into it. It is meant to be
// REBUILT, not patched: an environment's reset()/restore() calls rebuild() and adds its bodies
// again from a plain state struct, because an in-place reset is not bit-identical (broadphase
// pairs and cached contacts remember the past) and a fresh world is, run to run (see
// docs/design.md, 'Physics facts the worlds rely on').
//
// What stays across rebuilds: the collision configuration (its memory pools) and the
// dispatcher, which are empty and stateless once the old world's objects are removed; reusing
// them saves most of the cost of a rebuild. Everything that carries history (broadphase, pair
// cache, solver, world) is created anew.
//
// Every bundled world (door/, blocks/, valve/) is built on it the same way:
//  * `Shapes`: its collision shapes, made once per world object and shared by every rebuild
//    (a shape holds no simulation state);
//  * one bullet::World `world_`, configured once by the world's `physics_config()`;
//  * `build(state)`: the only place Bullet objects are made. It rebuilds world_, adds every
//    body, joint and motor of the state, and keeps the handles it will need in `Physics`
//    (plain pointers into world_, valid until the next build);
//  * restore(s) checks s and builds it; reset() draws a state and builds it;
//  * a step advances world_ by world_.step() only.
// When a world rebuilds is its own choice: the door keeps its world between control steps and
// drops cached contacts at each boundary (forget_contacts()); the blocks and the valve rebuild at
// the start of every primitive or control step from the state they recorded after the last one.
//
// Conventions kept by every lirf world:
//  * fixed time step dt = 1/240 s, one internal step per step() call (no interpolation);
//  * solver warm starting off by default, so cached impulses do not carry history either (a
//    world that rebuilds at every step may turn it on: nothing is cached across a rebuild);
//  * bodies never sleep (deactivation depends on the past too);
//  * poses are captured as the full basis matrix, never a quaternion, so capture() then
//    apply() gives back the same bits; apply() uses setCenterOfMassTransform, which also
//    refreshes the world inertia tensor (setWorldTransform would leave it stale).
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "lirf/core/error.hpp"

namespace lirf::envs::bullet {

// Physics time step of every bundled world.
inline constexpr btScalar dt = btScalar(1) / btScalar(240);

// The dynamic state of one rigid body, exactly as Bullet stores it.
struct BodyState {
  std::array<btScalar, 9> basis{1, 0, 0, 0, 1, 0, 0, 0, 1};  // rotation matrix, row-major
  std::array<btScalar, 3> origin{};
  std::array<btScalar, 3> linear_velocity{};
  std::array<btScalar, 3> angular_velocity{};
  friend bool operator==(const BodyState&, const BodyState&) = default;
};

// Flat numeric codec for world states (checkpoints store P and N as vectors of doubles; a
// double holds every float and double bit pattern exactly).
class FlatWriter {
 public:
  template <class T> void put(const T& v) { data_.push_back(static_cast<double>(v)); }
  template <class T, std::size_t N> void put(const std::array<T, N>& a) { for (const T& v : a) put(v); }
  void put(const BodyState& b) { put(b.basis); put(b.origin); put(b.linear_velocity); put(b.angular_velocity); }
  Eigen::VectorXd finish() const { return Eigen::Map<const Eigen::VectorXd>(data_.data(), Eigen::Index(data_.size())); }
 private:
  std::vector<double> data_;
};

class FlatReader {
 public:
  FlatReader(const Eigen::VectorXd& v, const char* where, Eigen::Index expected) : v_(v), where_(where) {
    if (v.size() != expected)
      throw Error(where, "state vector length differs from " + to_text(expected), to_text(v.size()));
  }
  double next() { return v_[i_++]; }
  template <class T> void get(T& out) { out = static_cast<T>(next()); }
  void get(bool& out) { out = next() != 0.0; }
  template <class T, std::size_t N> void get(std::array<T, N>& a) { for (T& v : a) get(v); }
  void get(BodyState& b) { get(b.basis); get(b.origin); get(b.linear_velocity); get(b.angular_velocity); }
 private:
  const Eigen::VectorXd& v_;
  const char* where_;
  Eigen::Index i_ = 0;
};
inline constexpr Eigen::Index body_state_size = 18;

inline btVector3 to_vector(const std::array<btScalar, 3>& v) { return {v[0], v[1], v[2]}; }
inline std::array<btScalar, 3> to_array(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform to_transform(const BodyState& s) {
  const auto& b = s.basis;
  return btTransform(btMatrix3x3(b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8]),
                     to_vector(s.origin));
}

// A body at rest at `pose`.
inline BodyState at_rest(const btTransform& pose) {
  BodyState s;
  const btMatrix3x3& m = pose.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.basis[3 * r + c] = m[r][c];
  s.origin = to_array(pose.getOrigin());
  return s;
}

inline BodyState capture(const btRigidBody& body) {
  BodyState s = at_rest(body.getCenterOfMassTransform());
  s.linear_velocity = to_array(body.getLinearVelocity());
  s.angular_velocity = to_array(body.getAngularVelocity());
  return s;
}

inline void apply(btRigidBody& body, const BodyState& s) {
  body.setCenterOfMassTransform(to_transform(s));
  body.setLinearVelocity(to_vector(s.linear_velocity));
  body.setAngularVelocity(to_vector(s.angular_velocity));
}

// Throws lirf::Error unless every number of the state is finite (restore() of user input).
inline void require_finite(const BodyState& s, const char* where, const char* body) {
  auto check = [&](auto const& a, const char* part) {
    for (btScalar v : a)
      if (!std::isfinite(v))
        throw Error(where, std::string(body) + " " + part + " must be finite", to_text(v));
  };
  check(s.basis, "basis");
  check(s.origin, "origin");
  check(s.linear_velocity, "linear velocity");
  check(s.angular_velocity, "angular velocity");
}

// How a body enters the world. Unset group/mask mean Bullet's defaults for the body kind
// (static bodies collide with dynamic ones only); mask 0 makes a body that touches nothing.
struct BodyOptions {
  std::optional<int> group, mask;
  btScalar friction = btScalar(0.5);
  btScalar restitution = 0;
  btScalar linear_damping = 0;
  btScalar angular_damping = 0;
  bool gravity = true;                  // false: this body ignores the world's gravity
  std::optional<btVector3> inertia;     // local inertia; default: from the shape and mass
};

enum class Dynamics { rigid, multibody };  // btDiscreteDynamicsWorld or btMultiBodyDynamicsWorld

struct WorldConfig {
  Dynamics dynamics = Dynamics::rigid;
  std::array<btScalar, 3> gravity{0, 0, btScalar(-9.81)};
  int solver_iterations = 10;
  bool warm_starting = false;  // on, cached contact impulses make a restored world diverge
};

class World {
 public:
  explicit World(WorldConfig config = {}) : config_(config) {
    collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
    create();
  }
  ~World() { destroy(); }
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  // Movable: Bullet only holds pointers to heap objects owned here, which do not move.
  World(World&& other) noexcept = default;
  World& operator=(World&& other) noexcept {
    if (this != &other) {
      destroy();
      config_ = other.config_;
      collision_config_ = std::move(other.collision_config_);
      dispatcher_ = std::move(other.dispatcher_);
      broadphase_ = std::move(other.broadphase_);
      solver_ = std::move(other.solver_);
      world_ = std::move(other.world_);
      owned_ = std::move(other.owned_);
    }
    return *this;
  }

  // Removes and deletes every body, constraint and shape and starts an empty, fresh world.
  // Pointers and references handed out before are invalid afterwards.
  void rebuild() {
    destroy();
    create();
  }

  btDiscreteDynamicsWorld& dynamics() { return *world_; }
  const btDiscreteDynamicsWorld& dynamics() const { return *world_; }
  btMultiBodyDynamicsWorld& multibody() {
    if (config_.dynamics != Dynamics::multibody)
      throw Error("bullet::World::multibody", "world was not configured with Dynamics::multibody",
                  "");
    return static_cast<btMultiBodyDynamicsWorld&>(*world_);
  }
  btCollisionDispatcher& dispatcher() { return *dispatcher_; }
  const WorldConfig& config() const { return config_; }

  // Any Bullet object (shape, body, constraint, multibody, link collider, ...) owned by this
  // world until the next rebuild; objects are deleted in reverse order of creation.
  template <class T, class... Args>
  T& own(Args&&... args) {
    T* p = new T(std::forward<Args>(args)...);
    owned_.emplace_back(p, [](void* q) { delete static_cast<T*>(q); });
    return *p;
  }

  template <class Shape, class... Args>
  Shape& shape(Args&&... args) {
    return own<Shape>(std::forward<Args>(args)...);
  }

  // A rigid body (mass 0: static) at `pose`, added to the world. It never sleeps.
  btRigidBody& add_body(btCollisionShape& shape, btScalar mass, const btTransform& pose,
                        const BodyOptions& options = {}) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) {
      if (options.inertia) inertia = *options.inertia;
      else shape.calculateLocalInertia(mass, inertia);
    }
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, &shape, inertia);
    info.m_startWorldTransform = pose;
    info.m_friction = options.friction;
    info.m_restitution = options.restitution;
    info.m_linearDamping = options.linear_damping;
    info.m_angularDamping = options.angular_damping;
    btRigidBody& body = own<btRigidBody>(info);
    body.setActivationState(DISABLE_DEACTIVATION);
    if (!options.gravity) body.setFlags(body.getFlags() | BT_DISABLE_WORLD_GRAVITY);
    const bool is_static = mass <= 0;
    const int group = options.group.value_or(is_static ? int(btBroadphaseProxy::StaticFilter)
                                                       : int(btBroadphaseProxy::DefaultFilter));
    const int mask = options.mask.value_or(
        is_static ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                  : int(btBroadphaseProxy::AllFilter));
    world_->addRigidBody(&body, group, mask);
    return body;
  }

  // A body placed and moving as `state` says.
  btRigidBody& add_body(btCollisionShape& shape, btScalar mass, const BodyState& state,
                        const BodyOptions& options = {}) {
    btRigidBody& body = add_body(shape, mass, to_transform(state), options);
    apply(body, state);
    return body;
  }

  // A constraint owned by the world but not yet simulated (add() it, remove() it at will).
  template <class C, class... Args>
  C& make_constraint(Args&&... args) {
    return own<C>(std::forward<Args>(args)...);
  }
  // Constraints are solved in the order they were added; remove the most recent first to
  // keep that order the same as in a world rebuilt with the remaining ones.
  void add(btTypedConstraint& c, bool disable_collisions_between_linked = true) {
    world_->addConstraint(&c, disable_collisions_between_linked);
  }
  void remove(btTypedConstraint& c) { world_->removeConstraint(&c); }
  template <class C, class... Args>
  C& add_constraint(bool disable_collisions_between_linked, Args&&... args) {
    C& c = make_constraint<C>(std::forward<Args>(args)...);
    add(c, disable_collisions_between_linked);
    return c;
  }

  // One physics step of dt. Forces applied before it act for this step only.
  void step() { world_->stepSimulation(dt, 0, dt); }

  // Drops every cached contact point. Called at a step boundary, it leaves the world in the
  // state a freshly rebuilt copy would have there (as long as the scene has at most one
  // possible contact pair, or pairs are created in the same order), so a trajectory replayed
  // from a restored state matches the original one bit for bit.
  void forget_contacts() {
    for (int i = 0; i < dispatcher_->getNumManifolds(); ++i)
      dispatcher_->getManifoldByIndexInternal(i)->clearManifold();
  }

 private:
  void create() {
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    if (config_.dynamics == Dynamics::multibody) {
      auto solver = std::make_unique<btMultiBodyConstraintSolver>();
      world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                          solver.get(), collision_config_.get());
      solver_ = std::move(solver);
    } else {
      solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
      world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                         solver_.get(), collision_config_.get());
    }
    world_->setGravity(to_vector(config_.gravity));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = config_.solver_iterations;
    if (!config_.warm_starting) info.m_solverMode &= ~SOLVER_USE_WARMSTARTING;
  }

  // Takes everything out of the world before anything is deleted, so the dispatcher is left
  // without manifolds and can serve the next world.
  void destroy() {
    if (world_) {
      for (int i = world_->getNumConstraints() - 1; i >= 0; --i)
        world_->removeConstraint(world_->getConstraint(i));
      if (config_.dynamics == Dynamics::multibody) {
        auto& mb = static_cast<btMultiBodyDynamicsWorld&>(*world_);
        for (int i = mb.getNumMultiBodyConstraints() - 1; i >= 0; --i)
          mb.removeMultiBodyConstraint(mb.getMultiBodyConstraint(i));
        for (int i = mb.getNumMultibodies() - 1; i >= 0; --i)
          mb.removeMultiBody(mb.getMultiBody(i));
      }
      btCollisionObjectArray& objects = world_->getCollisionObjectArray();
      for (int i = objects.size() - 1; i >= 0; --i) {
        if (btRigidBody* body = btRigidBody::upcast(objects[i])) world_->removeRigidBody(body);
        else world_->removeCollisionObject(objects[i]);
      }
    }
    world_.reset();
    solver_.reset();
    broadphase_.reset();
    while (!owned_.empty()) owned_.pop_back();  // reverse order of creation
  }

  using Owned = std::unique_ptr<void, void (*)(void*)>;

  WorldConfig config_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<Owned> owned_;
};

}  // namespace lirf::envs::bullet
