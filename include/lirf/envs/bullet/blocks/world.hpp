#pragma once
// WeightedBlocks: the paper's weighted block stacking task (appendix "Environment Details"),
// with primitives in Bullet instead of a Fetch in MuJoCo.
//
// Three visually identical 5 cm cubes lie in a walled tray; one of them weighs 1.0 kg, the other
// two 0.1 kg. The task is a standing tower of three with the heavy block at the bottom. The task
// robot acts through a pick-and-place primitive (4-D: pick x, y; place x, y); a block's weight
// becomes known once it has been picked ("hefting"). The IRF robot acts through a poking
// primitive (3-D: height, direction, magnitude) that delivers a bounded impulse: a heavy-on-top
// tower topples when its light base is poked, a heavy-at-bottom one does not (see
// docs/design.md, 'Physics facts the worlds rely on').
//
// Observation (12): per block (x, y, z, weight feature), contiguous per block, in an order drawn
// afresh at every reset so that a block's identity is not given by its slot. Positions are in
// workspace units (metres / 0.22), the same units as the pick and place actions, so that the
// (x, y) of a slot picks that block. The weight feature is -1 until the block has been picked,
// then 1 if it is the heavy one, 0 otherwise.
//
// Every primitive starts from a Bullet world freshly built from state(): a state holds the whole
// physical instance, and restore(s) followed by the same actions replays bit for bit.
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lirf/core/action.hpp"
#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/blocks/state.hpp"
#include "lirf/envs/bullet/primitives.hpp"
#include "lirf/envs/bullet/replay.hpp"
#include "lirf/envs/bullet/world.hpp"
#include "lirf/viz/recording.hpp"

namespace lirf::envs {

class WeightedBlocks {
 public:
  static constexpr int num_blocks = WeightedBlocksState::num_blocks;
  using Observation = Vec<4 * num_blocks>;
  using Action = Vec<4>;  // pick x, pick y, place x, place y; workspace units
  // Two placements build a tower; the rest leaves room to heft first and to rebuild.
  static constexpr int horizon = 6;

  // ---- the physical set-up ----------------------------------------------------------------
  static constexpr double half = 0.025;  // half edge of a cube (m)
  static constexpr double light_mass = 0.1, heavy_mass = 1.0;  // kg
  static constexpr double friction = 0.6;  // between any two surfaces
  static constexpr double tray = 0.25;     // inner half-size of the walled tray (m)
  static constexpr double workspace = 0.22;  // one action / observation unit (m)
  static constexpr double start_range = 0.15, start_separation = 0.08;  // reset layout (m)
  static constexpr double dt = 1.0 / 240.0;
  // A primitive simulates until every block has been still for `quiet_steps`, between
  // `min_settle` and `max_settle` physics steps (0.25 s and 2 s).
  static constexpr int min_settle = 60, max_settle = 480, quiet_steps = 12;
  static constexpr double rest_speed = 0.01, rest_spin = 0.1;  // m/s, rad/s
  // Picking takes the topmost block whose centre lies within `pick_tolerance` of the point.
  static constexpr double pick_tolerance = 0.035;
  // Poking: height range of the poker, and the largest impulse it delivers.
  static constexpr double poke_low = 0.005, poke_high = 0.145;  // m
  static constexpr double max_impulse = 1.0;                     // N s

  using BodyState = bullet::BodyState;  // pose (basis, origin) and velocities of one block
  using State = WeightedBlocksState;

  // ---- the IRF's view: the same world, poked ----------------------------------------------
  // Its observation is the task observation without the weights (every w reads -1): the poking
  // robot has hefted nothing, and a probe that saw the task robot's hefted weights could learn
  // to tell its negatives (built by a robot, weights shown) from its presented positives
  // (nothing picked) without poking at all.
  class Probe {
   public:
    using Observation = WeightedBlocks::Observation;
    using Action = Vec<3>;  // poke height, direction, magnitude
    // Two pokes: enough to poke and look; the scripted probe pokes once and then waits.
    static constexpr int horizon = 2;

    explicit Probe(WeightedBlocks& world) : world_(&world) {}
    // The poker holds no state between pokes: there is no robot to move back, and the blocks
    // stay as they are.
    Observation reset(Rng&) {
      world_->record(viz::Recorder::Event::probe_reset);
      return world_->frame();
    }
    Step<Observation> step(const Action& a) {
      Step<Observation> s = world_->poke(a);
      world_->record(viz::Recorder::Event::step);
      s.observation = world_->frame();
      return s;
    }
    Observation observe() const { return world_->frame(); }
    WeightedBlocks& world() const { return *world_; }

   private:
    WeightedBlocks* world_;
  };

  WeightedBlocks() {
    State s;  // a valid world before the first reset: three blocks in a row
    for (int b = 0; b < num_blocks; ++b) s.blocks[b] = upright(0.1 * (b - 1), 0, half, 0);
    build(s);
  }

  // A fresh layout: random non-overlapping positions and yaws, a random heavy block, nothing
  // hefted, a fresh slot order.
  Observation reset(Rng& rng) {
    State s;
    s.heavy = static_cast<int>(rng.index(num_blocks));
    s.order = random_order(rng);
    for (int b = 0; b < num_blocks; ++b) {
      double x, y;
      bool clear;
      do {  // rejection sampling: at most a handful of draws at this density
        x = rng.uniform(-start_range, start_range);
        y = rng.uniform(-start_range, start_range);
        clear = true;
        for (int o = 0; o < b; ++o)
          clear = clear && std::hypot(x - s.blocks[o].origin[0], y - s.blocks[o].origin[1]) >=
                               start_separation;
      } while (!clear);
      s.blocks[b] = upright(x, y, half, rng.uniform(-std::numbers::pi / 4, std::numbers::pi / 4));
    }
    build(s);
    record(viz::Recorder::Event::reset);
    return observe();
  }

  // A task episode from the world as it is (lirf::resume: LIRF+Verify's re-perform): the blocks
  // stay where the probe left them and there is no robot to bring back, so nothing changes; it
  // is here so that a replay recorder sees the re-perform begin.
  Observation resume(Rng&) {
    record(viz::Recorder::Event::resume);
    return observe();
  }

  // Pick-and-place: take the topmost block near the pick point, put it down at the place point
  // on whatever is highest there (a block or the table), release, let the world settle.
  Step<Observation> step(const Action& action) {
    const Action a = clip_action<4>(action, "WeightedBlocks::step",
                                    {"pick x", "pick y", "place x", "place y"});
    State s = state();
    const int b = topmost_at(s, a[0] * workspace, a[1] * workspace, pick_tolerance, -1);
    if (b >= 0) {  // picking nothing is a no-op
      s.revealed[b] = true;  // hefting reveals the weight
      const double x = a[2] * workspace, y = a[3] * workspace;
      const double gap = 0.002;  // released just above its support
      s.blocks[b] = upright(x, y, support_top(s, x, y, b) + half + gap, yaw_of(s.blocks[b]));
      build(s);
      settle();
    }
    record(viz::Recorder::Event::step);
    return {observe(), reward(), false};
  }

  Observation observe() const {
    Observation o;
    for (int k = 0; k < num_blocks; ++k) {
      const int b = state_.order[k];
      const auto& p = state_.blocks[b].origin;
      o.segment<4>(4 * k) << Scalar(p[0] / workspace), Scalar(p[1] / workspace),
          Scalar(p[2] / workspace), weight_feature(state_, b);
    }
    return o;
  }

  // The classifier's frame (lirf::frame), also what the probe sees: the observation with every
  // weight feature -1. A camera sees where the blocks are, not what they weigh; a D that saw
  // hefted weights would tell a heavy block on top from a single frame, and the task would need
  // no interaction (docs/results/block_stacking.md measures it).
  Observation frame() const {
    Observation o = observe();
    for (int k = 0; k < num_blocks; ++k) o[4 * k + 3] = Scalar(-1);
    return o;
  }

  // Between primitives the world is at rest and state_ is its exact record: captured once
  // after settling, or what was restored.
  State state() const { return state_; }

  Observation restore(const State& s) {
    validate(s);
    build(s);
    return observe();
  }

  // Ground truth: a standing tower of three with the heavy block at the bottom.
  bool success() const { return success(state()); }
  static bool success(const State& s) {
    const auto t = tower(s);
    return t && (*t)[0] == s.heavy;
  }
  // A standing tower of three in any order (what a poke can topple).
  bool standing() const { return tower(state()).has_value(); }

  // Which weights a sampled tower shows. `presented`: a tower put in front of the robot, which
  // has picked none of its blocks (every weight feature -1), as the paper's positives are.
  // `hefted`: a tower the robot built itself, whose upper two blocks it has picked and whose
  // base only half of the time (a single frame then shows whether a heavy block is on top).
  enum class TowerWeights { presented, hefted };

  // The user's actionable positive example: a heavy-at-bottom tower, presented.
  State sample_success(Rng& rng) const { return sample_tower(rng, 0, TowerWeights::presented); }

  // A freshly stacked tower with the heavy block at `heavy_level` (0 = bottom), anywhere in the
  // tray, each block a few millimetres off the axis and at a random yaw, showing `weights`.
  State sample_tower(Rng& rng, int heavy_level, TowerWeights weights = TowerWeights::hefted) const {
    require(heavy_level >= 0 && heavy_level < num_blocks, "WeightedBlocks::sample_tower",
            "heavy_level must be 0, 1 or 2", heavy_level);
    State s;
    s.heavy = static_cast<int>(rng.index(num_blocks));
    s.order = random_order(rng);
    std::array<int, num_blocks> levels{};  // levels[l] = block at level l
    const int first_light = (s.heavy + 1 + static_cast<int>(rng.index(2))) % num_blocks;
    const int second_light = num_blocks - s.heavy - first_light;
    for (int l = 0, k = 0; l < num_blocks; ++l)
      levels[l] = l == heavy_level ? s.heavy : (k++ == 0 ? first_light : second_light);
    const double x0 = rng.uniform(-0.12, 0.12), y0 = rng.uniform(-0.12, 0.12);
    const double jitter = 0.004;
    for (int l = 0; l < num_blocks; ++l) {
      const int b = levels[l];
      const double x = x0 + (l ? rng.uniform(-jitter, jitter) : 0.0);
      const double y = y0 + (l ? rng.uniform(-jitter, jitter) : 0.0);
      s.blocks[b] = upright(x, y, half + 2 * half * l,
                            rng.uniform(-std::numbers::pi / 4, std::numbers::pi / 4));
      // Drawn for the base whatever `weights` says, so that both kinds share their poses.
      const bool base_hefted = l == 0 && rng.bernoulli(0.5);
      s.revealed[b] = weights == TowerWeights::hefted && (l > 0 || base_hefted);
    }
    return s;
  }

  Probe probe() { return Probe(*this); }

  // The probe action that pokes at `height` (m) towards `angle` (rad, about z) with `impulse`
  // (N s): the inverse of the poke primitive's action mapping.
  static Probe::Action poke_action(double height, double angle, double impulse) {
    const auto unit = [](double v, double lo, double hi) { return Scalar(2 * (v - lo) / (hi - lo) - 1); };
    return {unit(height, poke_low, poke_high), Scalar(angle / std::numbers::pi),
            unit(impulse, 0.0, max_impulse)};
  }

  // ---- geometry on states (used by the world, its tests and its expert) ----------------------
  // Height of a block's top surface (its half extent along world z above the centre).
  static double top_of(const BodyState& b) {
    const auto& r = b.basis;  // row-major: the last row says how each body axis points up
    return b.origin[2] + half * (std::abs(r[6]) + std::abs(r[7]) + std::abs(r[8]));
  }
  static double distance_xy(const BodyState& b, double x, double y) {
    return std::hypot(b.origin[0] - x, b.origin[1] - y);
  }
  // The highest block (other than `skip`) whose centre is within `tolerance` of (x, y), or -1.
  static int topmost_at(const State& s, double x, double y, double tolerance, int skip) {
    int best = -1;
    for (int b = 0; b < num_blocks; ++b)
      if (b != skip && distance_xy(s.blocks[b], x, y) < tolerance &&
          (best < 0 || s.blocks[b].origin[2] > s.blocks[best].origin[2]))
        best = b;
    return best;
  }
  // The bottom-to-top block indices if the blocks form a standing tower of three.
  static std::optional<std::array<int, num_blocks>> tower(const State& s) {
    std::array<int, num_blocks> t{0, 1, 2};
    std::sort(t.begin(), t.end(), [&](int a, int b) {
      return s.blocks[a].origin[2] < s.blocks[b].origin[2];
    });
    const double tol = 0.01;  // a cube lying askew is off by far more
    if (std::abs(s.blocks[t[0]].origin[2] - half) > tol) return std::nullopt;
    for (int l = 1; l < num_blocks; ++l) {
      const BodyState &lo = s.blocks[t[l - 1]], &up = s.blocks[t[l]];
      if (std::abs(up.origin[2] - lo.origin[2] - 2 * half) > tol) return std::nullopt;
      if (distance_xy(up, lo.origin[0], lo.origin[1]) > half) return std::nullopt;
    }
    return t;
  }
  static Scalar weight_feature(const State& s, int b) {
    return s.revealed[b] ? Scalar(b == s.heavy ? 1 : 0) : Scalar(-1);
  }

 private:
  // ---- physics -----------------------------------------------------------------------------
  // Shapes, world_, build() and Physics: the pattern of every bundled world (see
  // lirf/envs/bullet/world.hpp).
  // The blocks rebuild at the start of every primitive, so solver warm starting carries nothing
  // from one primitive to the next and stays on (Bullet's default).
  static bullet::WorldConfig physics_config() {
    bullet::WorldConfig c;
    c.warm_starting = true;
    return c;
  }
  static_assert(btScalar(dt) == bullet::dt, "the blocks step bullet::World at their own dt");

  // Collision shapes never change: made once per world object and shared by every rebuild.
  struct Shapes {
    btBoxShape cube{btVector3(half, half, half)};
    btStaticPlaneShape ground{btVector3(0, 0, 1), 0};
    btBoxShape wall_x{btVector3(0.01, tray + 0.02, 0.1)};  // walls at x = +-(tray + 0.01)
    btBoxShape wall_y{btVector3(tray + 0.02, 0.01, 0.1)};
    btVector3 cube_inertia[2];
    Shapes() {
      cube.calculateLocalInertia(light_mass, cube_inertia[0]);
      cube.calculateLocalInertia(heavy_mass, cube_inertia[1]);
    }
  };

  // What build() put into world_, valid until the next build().
  struct Physics {
    std::array<btRigidBody*, num_blocks> blocks{};  // by block identity
  };

  // Rebuilds the Bullet world from `s`: the tray, then the blocks; `s` becomes state_.
  void build(const State& s) {
    world_.rebuild();
    state_ = s;
    // Bullet multiplies the two bodies' coefficients: sqrt(0.6) each gives 0.6 per contact.
    const btScalar mu = btScalar(std::sqrt(friction));
    bullet::BodyOptions tray_options;
    tray_options.friction = mu;
    tray_options.restitution = 0;
    const auto add_static = [&](btCollisionShape& shape, btVector3 at) {
      world_.add_body(shape, 0, btTransform(btMatrix3x3::getIdentity(), at), tray_options);
    };
    const btScalar w = btScalar(tray + 0.01);
    add_static(shapes_->ground, btVector3(0, 0, 0));
    add_static(shapes_->wall_x, btVector3(w, 0, 0.1f));
    add_static(shapes_->wall_x, btVector3(-w, 0, 0.1f));
    add_static(shapes_->wall_y, btVector3(0, w, 0.1f));
    add_static(shapes_->wall_y, btVector3(0, -w, 0.1f));
    // We decide when the world is at rest; Bullet's sleeping would be hidden state, and
    // bullet::World never lets a body sleep.
    for (int b = 0; b < num_blocks; ++b) {
      const bool heavy = b == s.heavy;
      bullet::BodyOptions options;
      options.friction = mu;
      options.restitution = 0;
      options.inertia = shapes_->cube_inertia[heavy ? 1 : 0];
      const btScalar mass = btScalar(heavy ? heavy_mass : light_mass);
      physics_.blocks[b] = &world_.add_body(shapes_->cube, mass, s.blocks[b], options);
    }
  }

  Scalar reward() const { return success() ? Scalar(1) : Scalar(0); }

  bool at_rest() const {
    for (const btRigidBody* b : physics_.blocks)
      if (b->getLinearVelocity().length2() > rest_speed * rest_speed ||
          b->getAngularVelocity().length2() > rest_spin * rest_spin)
        return false;
    return true;
  }

  // Simulates until the blocks are still (or the time is up); returns the physics steps taken.
  int settle() {
    int quiet = 0, n = 0;
    while (n < max_settle) {
      world_.step();
      ++n;
      quiet = at_rest() ? quiet + 1 : 0;
      if (n >= min_settle && quiet >= quiet_steps) break;
    }
    for (int b = 0; b < num_blocks; ++b) state_.blocks[b] = bullet::capture(*physics_.blocks[b]);
    physics_steps_ += n;
    return n;
  }

 public:
  // Physics steps simulated since construction (for benchmarks).
  long long physics_steps() const { return physics_steps_; }

  // ---- replay recording (lirf/viz/recording.hpp) ----------------------------------------------
  // The parts drawn: the tray's floor and walls, then the heavy block (drawn marked: the robot
  // sees three identical cubes) and the two light ones.
  std::vector<viz::BodyShape> replay_shapes() const {
    const std::array<double, 3> wall{0.55, 0.55, 0.58};
    const double w = tray + 0.02;
    std::vector<viz::BodyShape> parts{viz::box("tray floor", {w, w, 0.005}, {0.86, 0.86, 0.83}),
                                      viz::box("wall +x", {0.01, w, 0.02}, wall),
                                      viz::box("wall -x", {0.01, w, 0.02}, wall),
                                      viz::box("wall +y", {w, 0.01, 0.02}, wall),
                                      viz::box("wall -y", {w, 0.01, 0.02}, wall)};
    parts.push_back(viz::marked(viz::box("heavy block (1.0 kg)", {half, half, half}, {0.85, 0.2, 0.15}),
                                "drawn red for you: the three blocks look the same to the robot; a block's weight "
                                "shows only in the task observation, once the task robot has picked it"));
    for (int k = 1; k <= 2; ++k)
      parts.push_back(viz::box("light block " + std::to_string(k) + " (0.1 kg)", {half, half, half}, {0.95, 0.8, 0.3}));
    return parts;
  }
  void replay_poses(std::span<viz::Pose> out) const {
    const btMatrix3x3 identity = btMatrix3x3::getIdentity();
    const btScalar w = btScalar(tray + 0.01);
    out[0] = bullet::to_pose(btTransform(identity, btVector3(0, 0, btScalar(-0.005))));
    // Drawn lower than the colliding walls (0.2 m tall), so that the camera sees over them.
    out[1] = bullet::to_pose(btTransform(identity, btVector3(w, 0, btScalar(0.02))));
    out[2] = bullet::to_pose(btTransform(identity, btVector3(-w, 0, btScalar(0.02))));
    out[3] = bullet::to_pose(btTransform(identity, btVector3(0, w, btScalar(0.02))));
    out[4] = bullet::to_pose(btTransform(identity, btVector3(0, -w, btScalar(0.02))));
    // The heavy block first, whichever it is: the parts' colours hold for every episode.
    out[5] = bullet::to_pose(bullet::to_transform(state_.blocks[state_.heavy]));
    for (int b = 0, k = 6; b < num_blocks; ++b)
      if (b != state_.heavy) out[k++] = bullet::to_pose(bullet::to_transform(state_.blocks[b]));
  }
  // Records every later step into `r` (nullptr: none); the world's name and parts first.
  void attach(viz::Recorder* r) {
    recorder_ = r;
    if (r) r->describe("WeightedBlocks", replay_shapes());
  }

 private:
  // The poke primitive: a horizontal impulse, at `height`, on the first block the poker meets
  // when it travels along `direction` towards the middle of the blocks at that height.
  Step<Observation> poke(const Probe::Action& action) {
    const Probe::Action a = clip_action<3>(action, "WeightedBlocks::Probe::step",
                                           {"height", "direction", "magnitude"});
    const double z = to_range(a[0], poke_low, poke_high);
    const double angle = std::numbers::pi * a[1];
    const double impulse = to_range(a[2], 0.0, max_impulse);
    if (impulse <= 0) return {observe(), reward(), false};
    const State s = state();
    double cx = 0, cy = 0;
    int n = 0;
    for (const auto& b : s.blocks)
      if (std::abs(b.origin[2] - z) <= top_of(b) - b.origin[2]) {
        cx += b.origin[0];
        cy += b.origin[1];
        ++n;
      }
    if (n == 0) return {observe(), reward(), false};  // nothing at that height
    build(s);  // a poke from a restored state must replay bit for bit
    const btVector3 d(btScalar(std::cos(angle)), btScalar(std::sin(angle)), 0);
    const btVector3 middle(btScalar(cx / n), btScalar(cy / n), btScalar(z));
    const btVector3 from = middle - d * btScalar(0.5), to = middle + d * btScalar(0.5);
    btCollisionWorld::ClosestRayResultCallback hit(from, to);
    hit.m_collisionFilterMask = btBroadphaseProxy::DefaultFilter;  // blocks only, not the tray
    world_.dynamics().rayTest(from, to, hit);
    if (!hit.hasHit()) return {observe(), reward(), false};
    btRigidBody* body = const_cast<btRigidBody*>(btRigidBody::upcast(hit.m_collisionObject));
    body->applyImpulse(d * btScalar(impulse), hit.m_hitPointWorld - body->getCenterOfMassPosition());
    settle();
    return {observe(), reward(), false};
  }

  static BodyState upright(double x, double y, double z, double yaw) {
    return bullet::at_rest(btTransform(btQuaternion(btVector3(0, 0, 1), btScalar(yaw)),
                                       btVector3(btScalar(x), btScalar(y), btScalar(z))));
  }
  // The yaw of a cube, whichever face is down (a cube is the same every 90 degrees).
  static double yaw_of(const BodyState& b) {
    const auto& r = b.basis;  // row-major: column k is body axis k in the world
    int up = 0;  // the body axis closest to vertical
    for (int k = 1; k < 3; ++k)
      if (std::abs(r[6 + k]) > std::abs(r[6 + up])) up = k;
    const int side = (up + 1) % 3;
    return std::atan2(r[3 + side], r[side]);
  }
  // Height of the highest top surface that a cube placed at (x, y) would rest on.
  static double support_top(const State& s, double x, double y, int skip) {
    double top = 0;  // the table
    const double reach = 2 * half * std::numbers::sqrt2;  // footprints can touch
    for (int b = 0; b < num_blocks; ++b)
      if (b != skip && distance_xy(s.blocks[b], x, y) < reach) top = std::max(top, top_of(s.blocks[b]));
    return top;
  }
  static std::array<int, num_blocks> random_order(Rng& rng) {
    std::array<int, num_blocks> o{0, 1, 2};
    for (int i = num_blocks - 1; i > 0; --i)
      std::swap(o[i], o[rng.index(static_cast<std::uint64_t>(i) + 1)]);
    return o;
  }
  static void validate(const State& s) {
    const char* where = "WeightedBlocks::restore";
    require(s.heavy >= 0 && s.heavy < num_blocks, where, "heavy must be 0, 1 or 2", s.heavy);
    std::array<bool, num_blocks> seen{};
    for (int k : s.order) {
      require(k >= 0 && k < num_blocks && !seen[k], where, "order must be a permutation of 0..2", k);
      seen[k] = true;
    }
    for (const auto& b : s.blocks) {
      bullet::require_finite(b, where, "block");
      // Bullet takes the basis as given; a non-rotation would deform the cube's inertia.
      const btMatrix3x3 r = bullet::to_transform(b).getBasis();
      const btMatrix3x3 rrt = r * r.transpose();
      double error = std::abs(r.determinant() - 1);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) error = std::max(error, std::abs(rrt[i][j] - (i == j ? 1.0 : 0.0)));
      require(error < 1e-3, where, "basis must be a rotation", error);
    }
  }

  std::unique_ptr<Shapes> shapes_ = std::make_unique<Shapes>();  // outlives world_'s bodies
  bullet::World world_{physics_config()};
  void record(viz::Recorder::Event e) const {
    if (recorder_) [[unlikely]] recorder_->record(e, *this);
  }

  Physics physics_;
  viz::Recorder* recorder_ = nullptr;  // not owned
  State state_;  // the whole instance as of the last build or settle
  long long physics_steps_ = 0;
};

static_assert(InteractiveEnvironment<WeightedBlocks>);
static_assert(std::same_as<ProbeOf<WeightedBlocks>, WeightedBlocks::Probe>);

}  // namespace lirf::envs
