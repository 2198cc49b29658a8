// door_manual_irf: the Manual IRF baseline on the door, with the time left in the observation.
// Takes D from a door_locking checkpoint (stages 1-3 done), then trains a task policy from
// scratch against Eq. 2 with the world's scripted probe (grip the pull handle, pull back) in
// place of the learned pi_R, on door_locking's world (DoorLockingTask::World: two frames, the
// knob count and the time left for pi_T); evaluates LIRF and LIRF+Verify (the same scripted probe verifies) over
// 100 episodes.
//
// It separates the two halves of LIRF: how well Eq. 2 trains a task policy when the probe is
// sound, and (by comparison with door_locking) what the learned pi_R costs.
//
//   door_manual_irf [--seed N] [--checkpoint FILE] [--steps N]   (--help lists them)
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "lirf/envs/bullet/door.hpp"
#include "lirf/experiment/bullet/door.hpp"
#include "lirf/io/cli.hpp"
#include "lirf/io/progress.hpp"
#include "lirf/lirf.hpp"

namespace {

// door_locking's world: its checkpoint holds networks of these shapes.
using World = lirf::DoorLockingTask::World;

// The scripted probe reads the newest frame of the probe's history (the first 17 entries).
struct ManualProbe {
  using Observation = lirf::ProbeOf<World>::Observation;
  using Action = lirf::ProbeOf<World>::Action;
  lirf::envs::DoorLockScriptedProbe probe;
  Action act(const Observation& o, lirf::Rng& rng, bool deterministic) const {
    return probe.act(o.head<lirf::envs::DoorLock::Probe::Observation::RowsAtCompileTime>(), rng, deterministic);
  }
};

}  // namespace

int main(int argc, char** argv) {
  return lirf::run_program("door_manual_irf", [&]() -> int {
    std::uint64_t seed = 1;
    std::string ckpt = "door_locking_out/door_locking.ckpt";
    long steps = 300'000;
    lirf::CommandLine cli("door_manual_irf", "the Manual IRF baseline on the time-aware door, D from door_locking");
    cli.option("--seed", seed, "the seed of door_locking's run and of this one", lirf::at_least<std::uint64_t>(0));
    cli.option("--checkpoint", ckpt, "a door_locking checkpoint with stages 1-3 done");
    // The replay buffer holds every step, so the budget bounds its memory too.
    cli.option("--steps", steps, "task-policy training steps", lirf::within(1L, 10'000'000L));
    if (!cli.parse(argc, argv)) return 0;
    const auto t0 = std::chrono::steady_clock::now();

    // D: stage 1 of a door_locking run with the same seed, taken alone. This does not resume
    // that run (its pipeline was configured by door_locking's options), so it is not load().
    using Pipeline = lirf::LirfPipeline<World>;
    lirf::Rng d_rng(seed);
    Pipeline::ClassifierType d(lirf::ClassifierConfig{}, d_rng);  // its networks come from the file
    const std::uint64_t d_seed = Pipeline::load_classifier(ckpt, d);
    if (d_seed != seed)
      throw lirf::Error("door_manual_irf", "--checkpoint " + ckpt + " holds a run of seed " + std::to_string(d_seed) +
                                               ", not of --seed",
                        std::to_string(seed));
    std::fprintf(stderr, "D from %s (seed %llu)\n", ckpt.c_str(), static_cast<unsigned long long>(seed));

    lirf::SacConfig task;
    task.buffer_size = steps;
    task.learning_starts = 1000;
    task.threads = 2;  // bit-identical to one thread, faster on two cores
    const lirf::TaskRewardConfig task_reward;

    // Stage 4 with the scripted probe: the Manual IRF baseline.
    World world;
    lirf::Rng rng(seed + 200);
    lirf::DefaultTaskSac<World> pi_t(task, rng);
    ManualProbe probe;
    lirf::Progress progress("manual-irf lirf", steps);
    double recent = 0;
    const auto stats = lirf::train_lirf(world, pi_t, d, probe, task_reward, steps, rng,
                                        [&](const lirf::EpisodeInfo& e) {
                                          recent = e.episode == 1 ? e.ret : 0.9 * recent + 0.1 * e.ret;
                                          progress.update(e.step, {{"return", recent}});
                                        });
    progress.finish();

    // Evaluation: ground truth from here on.
    World eval_world;
    lirf::Rng eval_rng(seed + 7777);
    const auto plain = lirf::evaluate(eval_world, pi_t, 100, eval_rng);
    const auto verify = lirf::evaluate_verify(eval_world, pi_t, probe, d, 100, eval_rng);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("| Manual IRF, time-aware door | success (100 episodes) |\n|---|---|\n");
    std::printf("| LIRF | %.3f |\n| LIRF+Verify | %.3f (mean %.2f iterations) |\n", plain.success_rate,
                verify.success_rate, verify.mean_iterations);
    std::printf("\nmean D(o*) in training %.3f over %ld episodes; %.0f s, seed %llu\n", stats.mean_d_star,
                stats.episodes, seconds, static_cast<unsigned long long>(seed));
    std::printf("door_manual_irf lirf=%.3f lirf_verify=%.3f seconds=%.0f\n", plain.success_rate, verify.success_rate,
                seconds);
    return 0;
  });
}
