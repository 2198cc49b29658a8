// env_step: single-thread speed of the three bundled Bullet worlds under random actions.
// For each world, a fixed run of random actions with a reset every horizon; step() and reset()
// are timed apart, so the step rates exclude resets and reset_ms is the mean of reset() alone.
// Blocks and valve rebuild their Bullet world inside every primitive / control step (that is
// how they replay bit for bit), so that rebuild is part of their step cost, as in training.
//
// Physics steps are the Bullet world steps actually taken: WeightedBlocks and ScrewValve count
// them (physics_steps()); the door always takes DoorSpec::substeps per control step and nothing
// else steps its world, so its count is exact without a counter.
//
// Before the result lines, a raw Bullet run of a blocks-like scene (plane, walls, a 3-cube
// tower, no lirf code) gives the bare stepping rate to compare the worlds with.
//   env_step [--seed N] [--scale X]   (X multiplies the run lengths; default 1; --help)
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "lirf/envs/bullet/blocks.hpp"
#include "lirf/envs/bullet/door.hpp"
#include "lirf/envs/bullet/valve.hpp"
#include "lirf/io/cli.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <int N>
lirf::Vec<N> uniform_action(lirf::Rng& rng) {
  lirf::Vec<N> a;
  for (int i = 0; i < N; ++i) a[i] = lirf::Scalar(rng.uniform(-1, 1));
  return a;
}

struct Timing {
  long control_steps = 0;
  long long physics_steps = 0;
  double step_seconds = 0;
  int resets = 0;
  double reset_seconds = 0;
  double control_per_s() const { return control_steps / step_seconds; }
  double physics_per_s() const { return double(physics_steps) / step_seconds; }
  double reset_ms() const { return 1e3 * reset_seconds / resets; }
};

// `episodes` episodes of `horizon` steps. `reset(w)` starts an episode, `action(w)` draws the
// next random action, `step(w, a)` takes it, `physics(w, control_steps)` is the running total of
// Bullet steps (differences are taken, so any offset cancels).
template <class W, class Reset, class Action, class StepFn, class Physics>
Timing run(W& w, int episodes, int horizon, Reset reset, Action action, StepFn step,
           Physics physics) {
  Timing t;
  // Warm-up episode, untimed: first-touch page faults and pool growth are not the steady state.
  reset(w);
  for (int k = 0; k < horizon; ++k) step(w, action(w));
  const long long physics0 = physics(w, 0);
  for (int e = 0; e < episodes; ++e) {
    const auto r0 = Clock::now();
    reset(w);
    t.reset_seconds += seconds_since(r0);
    ++t.resets;
    const auto s0 = Clock::now();
    for (int k = 0; k < horizon; ++k) step(w, action(w));
    t.step_seconds += seconds_since(s0);
    t.control_steps += horizon;
  }
  t.physics_steps = physics(w, t.control_steps) - physics0;
  return t;
}

void report_detail(const char* what, const Timing& t) {
  std::printf("%-12s control_steps=%ld physics_steps=%lld (%.1f per step) step_s=%.3f resets=%d\n",
              what, t.control_steps, t.physics_steps, double(t.physics_steps) / t.control_steps,
              t.step_seconds, t.resets);
}

// Bare Bullet: a ground plane, four tray walls and three 5 cm cubes stacked, stepped at 240 Hz
// without deactivation; the same kind of scene WeightedBlocks settles. Also times building it.
struct RawRates {
  double physics_per_s, build_ms;
};
RawRates raw_bullet_tower(int steps, int builds) {
  btDefaultCollisionConfiguration config;
  btBoxShape cube(btVector3(0.025f, 0.025f, 0.025f));
  btStaticPlaneShape ground(btVector3(0, 0, 1), 0);
  btBoxShape wall_x(btVector3(0.01f, 0.27f, 0.1f)), wall_y(btVector3(0.27f, 0.01f, 0.1f));
  struct Scene {
    btCollisionDispatcher dispatcher;
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    std::vector<std::unique_ptr<btRigidBody>> bodies;
    btDiscreteDynamicsWorld world;
    explicit Scene(btDefaultCollisionConfiguration* c)
        : dispatcher(c), world(&dispatcher, &broadphase, &solver, c) {}
    ~Scene() {
      for (auto& b : bodies) world.removeRigidBody(b.get());
    }
  };
  auto build = [&] {
    auto s = std::make_unique<Scene>(&config);
    s->world.setGravity(btVector3(0, 0, -9.81f));
    auto add = [&](btCollisionShape& shape, btScalar mass, btVector3 at) {
      btVector3 inertia(0, 0, 0);
      if (mass > 0) shape.calculateLocalInertia(mass, inertia);
      btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, &shape, inertia);
      info.m_startWorldTransform.setOrigin(at);
      info.m_friction = 0.775f;  // sqrt(0.6): 0.6 per contact, as in WeightedBlocks
      s->bodies.push_back(std::make_unique<btRigidBody>(info));
      s->bodies.back()->setActivationState(DISABLE_DEACTIVATION);
      s->world.addRigidBody(s->bodies.back().get());
    };
    add(ground, 0, {0, 0, 0});
    add(wall_x, 0, {0.26f, 0, 0.1f});
    add(wall_x, 0, {-0.26f, 0, 0.1f});
    add(wall_y, 0, {0, 0.26f, 0.1f});
    add(wall_y, 0, {0, -0.26f, 0.1f});
    for (int l = 0; l < 3; ++l) add(cube, l == 0 ? 1.0f : 0.1f, {0, 0, 0.025f + 0.05f * l});
    return s;
  };
  const auto b0 = Clock::now();
  for (int i = 0; i < builds; ++i) build();
  const double build_s = seconds_since(b0);
  auto scene = build();
  const auto t0 = Clock::now();
  for (int i = 0; i < steps; ++i) scene->world.stepSimulation(1.0f / 240, 0, 1.0f / 240);
  return {steps / seconds_since(t0), 1e3 * build_s / builds};
}

}  // namespace

int main(int argc, char** argv) {
  return lirf::run_program("env_step", [&]() -> int {
    std::uint64_t seed = 1;
    double scale = 1;
    lirf::CommandLine cli("env_step", "single-thread speed of the three Bullet worlds under random actions");
    cli.option("--seed", seed, "the seed of the worlds and the random actions", lirf::at_least<std::uint64_t>(0));
    // At most 100: the longest run, raw Bullet's 100000 * X steps, stays well within an int.
    cli.option("--scale", scale, "multiply the run lengths", lirf::within(1e-6, 100.0));
    if (!cli.parse(argc, argv)) return 0;
    auto episodes = [&](int n) { return std::max(1, int(n * scale)); };
    lirf::Rng rng(seed);
    using namespace lirf::envs;

    // ---- door: uniformly random hand actions ---------------------------------------------------
    DoorLock door;
    const Timing d = run(
        door, episodes(150), DoorLock::horizon, [&](DoorLock& w) { w.reset(rng); },
        [&](DoorLock&) { return uniform_action<5>(rng); },
        [](DoorLock& w, const DoorLock::Action& a) { w.step(a); },
        [](const DoorLock&, long control_steps) {
          return static_cast<long long>(control_steps) * DoorSpec::substeps;
        });

    // ---- blocks: pick a random block, place it anywhere ----------------------------------------
    // Uniform pick points would mostly miss the blocks (a no-op primitive that simulates nothing),
    // so the pick aims at a random block's observed position; the place point is uniform.
    WeightedBlocks blocks;
    auto block_action = [&](WeightedBlocks& w) {
      const auto o = w.observe();
      const int k = int(rng.index(WeightedBlocks::num_blocks));
      return WeightedBlocks::Action(o[4 * k], o[4 * k + 1], lirf::Scalar(rng.uniform(-1, 1)),
                                    lirf::Scalar(rng.uniform(-1, 1)));
    };
    const Timing b = run(
        blocks, episodes(500), WeightedBlocks::horizon, [&](WeightedBlocks& w) { w.reset(rng); },
        block_action, [](WeightedBlocks& w, const WeightedBlocks::Action& a) { w.step(a); },
        [](const WeightedBlocks& w, long) { return w.physics_steps(); });
    // The probe: uniformly random pokes at a freshly stacked tower (heavy block at a random
    // level), the IRF's situation; the restore is its reset.
    auto probe = blocks.probe();
    const Timing bp = run(
        blocks, episodes(750), WeightedBlocks::Probe::horizon,
        [&](WeightedBlocks& w) { w.restore(w.sample_tower(rng, int(rng.index(3)))); },
        [&](WeightedBlocks&) { return uniform_action<3>(rng); },
        [&](WeightedBlocks&, const WeightedBlocks::Probe::Action& a) { probe.step(a); },
        [](const WeightedBlocks& w, long) { return w.physics_steps(); });

    // ---- valve: uniformly random joint targets ------------------------------------------------
    ScrewValve valve;
    const Timing v = run(
        valve, episodes(25), ScrewValve::horizon, [&](ScrewValve& w) { w.reset(rng); },
        [&](ScrewValve&) { return uniform_action<ScrewValve::num_joints>(rng); },
        [](ScrewValve& w, const ScrewValve::Action& a) { w.step(a); },
        [](const ScrewValve& w, long) { return w.physics_steps(); });

    const RawRates raw = raw_bullet_tower(std::max(1, int(100000 * scale)), episodes(2000));

    report_detail("door", d);
    report_detail("blocks", b);
    report_detail("blocks-probe", bp);
    std::printf("%-12s probe_physics_steps_per_s=%.0f tower_restore_ms=%.4f\n", "blocks-probe",
                bp.physics_per_s(), bp.reset_ms());
    report_detail("valve", v);
    std::printf("raw_bullet scene=plane+walls+3-cube-tower physics_steps_per_s=%.0f build_ms=%.4f\n",
                raw.physics_per_s, raw.build_ms);
    std::printf("env_step world=door control_steps_per_s=%.0f physics_steps_per_s=%.0f reset_ms=%.4f\n",
                d.control_per_s(), d.physics_per_s(), d.reset_ms());
    std::printf("env_step world=blocks control_steps_per_s=%.1f physics_steps_per_s=%.0f "
                "reset_ms=%.4f probe_steps_per_s=%.1f\n",
                b.control_per_s(), b.physics_per_s(), b.reset_ms(), bp.control_per_s());
    std::printf("env_step world=valve control_steps_per_s=%.0f physics_steps_per_s=%.0f reset_ms=%.4f\n",
                v.control_per_s(), v.physics_per_s(), v.reset_ms());
    return 0;
  });
}
