// custom_interactive_world: the template to copy when you bring a world of your own to LIRF.
//
// LIRF is for worlds whose success cannot be seen in one observation. This file holds one such
// world, small enough to read in a sitting (no Bullet, no physics engine: two numbers and a
// hand), written the way a world must be for the whole pipeline: it satisfies
// lirf::InteractiveEnvironment (checked by the static_assert below it). main() then runs the
// composed pipeline (VICE -> negatives -> IRF -> LIRF) on it at a small budget and prints the
// success rates of VICE, LIRF and LIRF+Verify, measured with ground truth.
//
// To bring your own world: replace LatchedDrawer's members one by one, keeping each contract
// written above it, then the budgets in config(). docs/bring-your-own-world.md explains every
// member in more depth; the bundled Bullet worlds (include/lirf/envs/bullet/) are larger
// examples of the same shape.
//   custom_interactive_world [--seed N] [--scale X]   (X multiplies every training budget; --help)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include "lirf/lirf.hpp"  // everything but Bullet: clip_action, wrappers, SAC, the pipeline, io

namespace {

using lirf::Rng;
using lirf::Scalar;
using lirf::Vec;

constexpr double deg = std::numbers::pi / 180;

// ---- the world ---------------------------------------------------------------------------------
//
// A drawer slides in and out (opening p in [0, 1], 0 = shut). Behind its front, out of sight, a
// cam on an axle (angle theta) catches the frame when the drawer is shut and the cam is within
// 40 degrees of upright: the drawer is then latched, and a latched drawer does not open. The
// robot turns the cam by a knob on the front; the knob has four identical lobes, so it shows
// theta only modulo 90 degrees. A latched drawer and a shut one whose cam is a quarter turn off
// look exactly the same: that is the aliasing. The robot also has a hand, which it moves along
// the drawer's front; where the hand is says nothing about the drawer.
//
// Episodes start with the drawer open and the cam a quarter turn (+-10 degrees) off, which looks
// like a latched drawer: shutting the drawer looks like success to any classifier of single
// frames, yet the cam must still be turned back by 90 degrees, three full-range turns.
class LatchedDrawer {
 public:
  // -- the task view (Environment) -------------------------------------------------------------
  // Observation: what the task robot sees. Fixed-size float vectors (lirf::Vec<N>).
  //   0 drawer opening p   1-2 sin 4 theta, cos 4 theta (the four-lobed knob)   3 hand position
  using Observation = Vec<4>;
  // Action in [-1, 1]: push (> 0 shuts, < 0 pulls open), turn the knob, move the hand.
  using Action = Vec<3>;
  // Episode length. The training loop ends every episode here; a short horizon brings the
  // terminal reward of stage 4 (Eq. 2) often enough.
  static constexpr int horizon = 8;

  // The physics, in one place. Full push at half the action range keeps SAC's optimum away from
  // the saturated ends of its tanh, where its exploration collapses.
  static constexpr double push_rate = 0.25, turn_rate = 30 * deg, reach_rate = 0.25;
  static constexpr double shut_below = 0.05, latch_half_width = 40 * deg;
  static constexpr double pull_rate = 0.3;                // the probe's pull
  static constexpr double hand_home = 0.1, handle = 1.0;  // hand positions along the front

  // The whole physical instance, hidden parts included: what restore() needs to bring the world
  // back exactly. An Eigen vector is a SerializableState as it is, so the pipeline can save the
  // success examples P and the negatives N in its checkpoints; a struct would need
  // to_vector()/from_vector() (as the Bullet worlds' states have).
  using State = Eigen::Vector3d;  // (p, theta in radians, hand)

  // A new random instance, drawn from `rng` only: a seed must give the same run every time.
  Observation reset(Rng& rng) {
    s_ = State(rng.uniform(0.5, 1.0), rng.uniform(80 * deg, 100 * deg),
               hand_home + rng.uniform(-0.05, 0.05));
    return observe();
  }

  // One control step. The world's own reward is not what LIRF learns from (Eqs. 1 and 2 come
  // from the classifier); the sparse ground truth here serves baselines that pay it.
  lirf::Step<Observation> step(const Action& action) {
    // Out-of-range components are clipped; a NaN or an infinity throws lirf::Error naming it.
    const Action a = lirf::clip_action<3>(action, "LatchedDrawer::step", {"push", "turn", "reach"});
    s_[1] = wrap(s_[1] + a[1] * turn_rate);  // the cam first: a drawer can be latched as it shuts
    slide(-std::clamp(2.0 * a[0], -1.0, 1.0) * push_rate);
    s_[2] = std::clamp(s_[2] + a[2] * reach_rate, 0.0, 1.0);
    return {observe(), success() ? Scalar(1) : Scalar(0), false};
  }

  // What the robot would see now, without changing anything. It must not leak the hidden
  // variable (theta beyond its four-fold symmetry), or a single-frame classifier could learn
  // success directly and there would be nothing for LIRF to do.
  Observation observe() const {
    return Observation(Scalar(s_[0]), Scalar(std::sin(4 * s_[1])), Scalar(std::cos(4 * s_[1])),
                       Scalar(s_[2]));
  }

  // -- actionable examples (ActionableEnvironment) ---------------------------------------------
  State state() const { return s_; }
  // Brings back a state exactly (the IRF restores P and N again and again). It checks its
  // input: a state from a file or a user is not to be trusted.
  Observation restore(const State& s) {
    const char* where = "LatchedDrawer::restore";
    lirf::require(s.allFinite(), where, "state must be finite", s.transpose());
    lirf::require(s[0] >= 0 && s[0] <= 1, where, "opening must be in [0, 1]", s[0]);
    lirf::require(s[2] >= 0 && s[2] <= 1, where, "hand must be in [0, 1]", s[2]);
    s_ = State(s[0], wrap(s[1]), s[2]);
    return observe();
  }
  // Ground truth, for evaluation only: lirf's learning code never calls it.
  bool success() const { return latched(); }
  // One success example as the user would hand it over: a latched drawer, its cam near upright
  // (which looks just like the start). Vary what real successes vary (here the hand, anywhere),
  // so that the classifier cannot key on one pose.
  State sample_success(Rng& rng) {
    return State(0.0, rng.uniform(-10 * deg, 10 * deg), rng.uniform(0.0, 1.0));
  }

  // -- optional: what the classifier judges ----------------------------------------------------
  // Without frame(), the classifier D judges observe(). The hand is left out: where it happens
  // to be says nothing about the drawer, and judging it would make D(o*) depend on where the
  // probe leaves its hand.
  using Frame = Vec<3>;
  Frame frame() const { return observe().head<3>(); }

  // -- optional: handing the world back to the task robot --------------------------------------
  // LIRF+Verify re-performs the task after the probe had the world. resume() says what that
  // hand-over means: here the hand comes home, the drawer and the cam stay as the probe left
  // them. Without resume(), the task episode would go on from observe(), with the hand at the
  // handle, where the task robot never starts.
  Observation resume(Rng& rng) {
    s_[2] = hand_home + rng.uniform(-0.05, 0.05);
    return observe();
  }

  // -- the probe view (InteractiveEnvironment) --------------------------------------------------
  // The IRF's robot acts on the same world through its own view, with its own observation,
  // action and horizon. It holds a pointer to the world, not a copy: the pipeline takes a fresh
  // view after every restore.
  class Probe {
   public:
    using Observation = Vec<1>;  // it feels only how far the drawer is open
    using Action = Vec<1>;       // pull (> 0) on the handle
    static constexpr int horizon = 3;  // short: the probe only has to reveal
    explicit Probe(LatchedDrawer& world) : w_(&world) {}
    // Moves only the probing robot (its hand to the handle); the drawer and the cam, the
    // object under test, stay exactly as they were.
    Observation reset(Rng&) {
      w_->s_[2] = handle;
      return observe();
    }
    // The step reward is ignored: the probe is paid Eq. 1 from the classifier.
    lirf::Step<Observation> step(const Action& action) {
      const Action a = lirf::clip_action<1>(action, "LatchedDrawer::Probe::step", {"pull"});
      w_->slide(std::clamp(2.0 * a[0], -1.0, 1.0) * pull_rate);
      return {observe(), 0, false};
    }
    Observation observe() const { return Observation(Scalar(w_->s_[0])); }

   private:
    LatchedDrawer* w_;
  };
  Probe probe() { return Probe(*this); }

 private:
  bool latched() const { return s_[0] < shut_below && std::abs(s_[1]) < latch_half_width; }
  // Moves the drawer by dp, within [0, 1]; a latched drawer does not open.
  void slide(double dp) {
    const double p = std::clamp(s_[0] + dp, 0.0, 1.0);
    if (!(latched() && p > s_[0])) s_[0] = p;
  }
  // An angle in (-pi, pi].
  static double wrap(double a) {
    a = std::remainder(a, 2 * std::numbers::pi);
    return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
  }

  State s_ = State(1.0, 90 * deg, hand_home);
};

// The check that names a missing or mistyped member here, by concept, rather than deep inside
// the pipeline.
static_assert(lirf::InteractiveEnvironment<LatchedDrawer>);

// Two drawers that differ only in the hidden cam give the same frame, and success tells them
// apart: the aliasing is real. Worth a test of its own in your world.
void check_aliasing() {
  LatchedDrawer w;
  const auto latched = w.restore(LatchedDrawer::State(0.0, 5 * deg, 0.5));
  const bool latched_success = w.success();
  const auto quarter_off = w.restore(LatchedDrawer::State(0.0, 95 * deg, 0.5));
  const double gap = (latched - quarter_off).cwiseAbs().maxCoeff();
  lirf::require(latched_success && !w.success() && gap < 1e-6, "custom_interactive_world",
                "a latched drawer and one a quarter turn off must look the same", gap);
}

// ---- the pipeline ------------------------------------------------------------------------------

// The wrappers. History: the policies see the last 4 observations, so that the task policy can
// tell how far it has turned the knob, which one observation shows only modulo 90 degrees; the
// probe view is wrapped too. TimeFeature: the task policy also sees how much of the episode is
// left. Stage 4 pays its reward once, at the horizon (Eq. 2); without the time left, the same
// observation is paid nothing before the horizon and D(o*) at it, and the critic has to average
// the two. A world needs it whenever its task policy cannot tell the time from what it sees,
// which is the usual case (docs/bring-your-own-world.md, 'Wrappers: History and TimeFeature').
// ProbeClock::none: the probe is paid at every step (Eq. 1), so it needs no clock.
using World = lirf::TimeFeature<lirf::History<LatchedDrawer, 4>, lirf::ProbeClock::none>;
using TaskSac = lirf::Sac<17, 3, lirf::Mlp<17, 64, 64, 6>, lirf::Mlp<20, 64, 64, 1>>;
using ProbeSac = lirf::Sac<4, 1, lirf::Mlp<4, 64, 64, 2>, lirf::Mlp<5, 64, 64, 1>>;
using Classifier = lirf::Vice<lirf::Mlp<3, 64, 64, 1>>;  // D judges one frame
using Pipeline = lirf::LirfPipeline<World, TaskSac, Classifier, ProbeSac>;

long scaled(long steps, double scale) { return std::max(1L, std::lround(steps * scale)); }

// Budgets for a world this small: smaller networks, a larger learning rate and a smaller batch
// than the paper's defaults (lirf::SacConfig{}), which are sized for the Bullet worlds.
lirf::LirfPipelineConfig config(std::uint64_t seed, double scale) {
  lirf::SacConfig sac;
  sac.batch_size = 128;
  sac.buffer_size = 50'000;
  sac.learning_starts = 500;
  sac.actor_lr = sac.critic_lr = sac.alpha_lr = 1e-3;
  lirf::LirfPipelineConfig c;
  c.seed = seed;
  c.positives = 100;                          // |P|: success examples, from sample_success
  c.negatives = 100;                          // |N|: outcomes of VICE's policy
  c.vice_steps = scaled(8'000, scale);        // stage 1: D and pi_T^0 by VICE
  c.irf_steps = scaled(3'000, scale);         // stage 3: the probe pi_R
  c.lirf_steps = scaled(15'000, scale);       // stage 4: pi_T on Eq. 2
  c.task = c.probe = sac;
  c.vice.classifier.batch_size = 128;
  c.vice.classifier.lr = 1e-3;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  return lirf::run_program("custom_interactive_world", [&]() -> int {
    std::uint64_t seed = 1;
    double scale = 1;
    lirf::CommandLine cli("custom_interactive_world",
                          "the template world through the whole pipeline: VICE, LIRF, LIRF+Verify");
    cli.option("--seed", seed, "the pipeline's seed", lirf::at_least<std::uint64_t>(0));
    cli.option("--scale", scale, "multiply every training budget (0.02 is a smoke run)",
               lirf::within(1e-6, 100.0));
    if (!cli.parse(argc, argv)) return 0;
    check_aliasing();

    World world;
    Pipeline pipeline(world, config(seed, scale));
    pipeline.run();  // pass a path to checkpoint after every stage

    // Ground-truth success rates on fresh episodes (evaluation, not learning, reads success()).
    const int episodes = 200;
    Rng rng(seed + 1000);
    const auto vice = lirf::evaluate(world, pipeline.initial_task_policy(), episodes, rng);
    const auto lirf_only = lirf::evaluate(world, pipeline.task_policy(), episodes, rng);
    const auto verify = lirf::evaluate_verify(world, pipeline.task_policy(), pipeline.probe_policy(),
                                              pipeline.classifier(), episodes, rng);
    std::printf("success rates over %d episodes (seed %llu, scale %g):\n", episodes,
                static_cast<unsigned long long>(seed), scale);
    std::printf("  VICE (pi_T^0)  %.2f\n", vice.success_rate);
    std::printf("  LIRF (pi_T)    %.2f\n", lirf_only.success_rate);
    std::printf("  LIRF+Verify    %.2f  (claimed %.2f, false claims %.2f, mean iterations %.1f)\n",
                verify.success_rate, verify.claimed_rate, verify.false_claim_rate,
                verify.mean_iterations);
    std::printf("custom_interactive_world vice=%.3f lirf=%.3f lirf_verify=%.3f\n", vice.success_rate,
                lirf_only.success_rate, verify.success_rate);
    return 0;
  });
}
