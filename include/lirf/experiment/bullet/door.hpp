#pragma once
// The paper's door experiments on the bundled Bullet door, as tasks for run_experiment
// (protocol.hpp): DoorLockingTask (the main job, examples/door_locking) and DoorClosingTask
// (the appendix's fully observed control task, examples/door_closing).
#include <cmath>
#include <numbers>
#include <string>

#include "lirf/core/angle_odometry.hpp"
#include "lirf/core/attempt_feature.hpp"
#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/envs/bullet/door.hpp"
#include "lirf/experiment/protocol.hpp"

namespace lirf {

namespace door_task_detail {
// Both policies see the last two frames; the task policy also the time left, so that the reward
// Eq. 2 pays at T is Markov; the probe not (ProbeClock::none). Door closing's world.
template <class Door>
using World = TimeFeature<History<Door, 2>, ProbeClock::none>;

// The same world where pi_T also sees how many times in a row Verify handed it the world back
// (attempt_feature.hpp), for Verify-aware training (DoorLockingReperformTask).
template <class Door>
using ReperformWorld = TimeFeature<AttemptFeature<History<Door, 2>>, ProbeClock::none>;

// The same world where every frame also carries how far the knob has turned since the episode
// began (angle_odometry.hpp; observation 15-16 is the knob's sin 4 theta, cos 4 theta, and the
// knob turns at most 34 degrees a step, under the 45 the count needs): door locking's world. The
// probe's view and D's do not include the count. On Verify's re-perform the count begins again
// (OdometryOnResume::restart), so a pi_T that was not believed turns as far again: with a sound
// verdict that walks the latch round a quarter at a time until it locks, and carrying the count
// over instead cost more than it saved at the calibrated threshold (docs/results/door_locking.md,
// "Re-perform: a fresh count or the one carried over").
template <class Door>
using OdometryWorld = TimeFeature<History<AngleOdometry<Door, 15, 4>, 2>, ProbeClock::none>;

// The raw door under any stack of wrappers.
template <class Door, class W>
const Door& raw(const W& w) {
  if constexpr (std::same_as<W, Door>) return w;
  else return raw<Door>(w.base());
}

template <class Door>
LirfPipelineConfig config(const ExperimentOptions& o) {
  LirfPipelineConfig c;
  c.positives = 110;  // the paper's door used 110 actionable positives
  c.vice_steps = scaled(60'000, o.scale);
  c.negatives = 200;
  // N from pi_T^0's mode (it closes the door: pi_R learns to pull) and its samples (mostly open
  // doors: pi_R learns not to shut them, or LIRF would learn to leave doors open for it to shut).
  c.negative_rollouts = NegativeRollouts::mixed;
  c.irf_steps = scaled(40'000, o.scale);  // 800 probe episodes
  // Stage 4 is most of the run. With the knob count pi_T finds the latch turn in well under this
  // budget, and without the count a budget several times larger still left seeds short
  // (docs/results/door_locking.md, "pi_T counts its knob turns" and "Stage 4 budget and batch").
  c.lirf_steps = scaled(300'000, o.scale);
  // pi_T starts from scratch (fine-tuned, it lost pi_T^0's door closing), and a copy of pi_R
  // keeps learning on pi_T's outcomes so that pi_T cannot settle on states the stage-3 pi_R
  // misjudges (irf_refresh.hpp; docs/results/door_locking.md, sections "From scratch or
  // fine-tuned" and "IRF refresh").
  c.start = LirfStart::from_scratch;
  // D* is the least D over the probe's frames: a learned pi_R sometimes pulls an unlocked door
  // open and pushes it shut again (--verdict final gives the paper's D(o*)).
  c.task_reward.judge.verdict = IrfVerdict::least;
  c.irf_refresh.every = 10;   // task episodes between refreshes
  c.irf_refresh.steps = 100;  // two probe episodes each: 0.2 probe steps per task step
  c.irf_refresh.recent = 200;
  c.task.buffer_size = std::max(c.vice_steps, c.lirf_steps);
  c.task.learning_starts = 1000;
  // Stage 4's SAC: pi_T^0's with a batch of 128. Half the batch halves the update, which is most
  // of stage 4, and seeds that had not found the turn at the full batch found it with the
  // smaller one (docs/results/door_locking.md, section "Stage 4 budget and batch").
  c.lirf_task = c.task;
  c.lirf_task->batch_size = 128;
  c.probe.buffer_size = c.irf_steps;
  c.probe.learning_starts = 1000;
  return c;
}

// GAIfO's demonstrator: the scripted expert on the raw door under the wrappers.
template <class Door, class W = World<Door>>
struct Expert {
  envs::DoorLockExpert expert;
  typename W::Action operator()(const W& w, Rng& rng) const { return expert.act(raw<Door>(w), rng); }
};
}  // namespace door_task_detail

// Where pi_T leaves the door (ground truth, evaluation only). The knob looks the same every 90°,
// so a latch a quarter turn before the window (or past it) looks locked to pi_T: the counts by
// quarter say whether it failed to close the door or did not know how far it had turned. They
// are taken at the end of the LIRF evaluation's own episodes, so `locked` is its success count.
struct LatchOutcomes {
  int episodes = 0, locked = 0, open = 0;
  int quarter[5] = {};  // closed, not locked: latch nearest -180°, -90°, 0° (window's edge), 90°, 180°

  template <class World>
  void operator()(const World& world, const EvaluationEpisode&) {
    const envs::DoorLock& door = door_task_detail::raw<envs::DoorLock>(world);
    ++episodes;
    if (door.locked()) ++locked;
    else if (!door.door_closed()) ++open;
    else ++quarter[2 + static_cast<int>(std::lround(door.latch_angle() / (std::numbers::pi / 2)))];
  }
  std::string markdown() const {
    return "| LIRF, where pi_T leaves the door (the same " + std::to_string(episodes) + " episodes) | locked " +
           std::to_string(locked) + ", open " + std::to_string(open) + "; closed with the latch a quarter short " +
           std::to_string(quarter[3]) + ", at the window's edge " + std::to_string(quarter[2]) +
           ", a quarter past " + std::to_string(quarter[1]) + ", half a turn off " +
           std::to_string(quarter[0] + quarter[4]) + " |\n";
  }
};

// The main job. pi_T sees two frames, the time left and how far it has turned the knob: with the
// frames alone it cannot tell a quarter turn from a half, and stopped with the latch a quarter
// short on about half the doors (docs/results/door_locking.md).
struct DoorLockingTask {
  using World = door_task_detail::OdometryWorld<envs::DoorLock>;
  using Pipeline = LirfPipeline<World>;
  static constexpr const char* name = "door_locking";
  static Pipeline::Config config(const ExperimentOptions& o) { return door_task_detail::config<envs::DoorLock>(o); }
  using Expert = door_task_detail::Expert<envs::DoorLock, World>;
  using ScriptedProbe = OnNewestFrame<envs::DoorLockScriptedProbe, 2>;
  using Outcomes = LatchOutcomes;
};

// Door locking on two frames without the count, with Verify-aware training where pi_T sees the attempt: after a verdict of "no
// success" up to three episodes in a row continue from the world as the probe left it
// (TaskRewardConfig::retries), and pi_T observes that it is re-performing (AttemptFeature), so
// that it can learn to act differently on a re-perform than on a first try. The refreshed pi_R
// keeps learning on fresh starts' outcomes only.
struct DoorLockingReperformTask {
  using World = door_task_detail::ReperformWorld<envs::DoorLock>;
  using Pipeline = LirfPipeline<World>;
  static constexpr const char* name = "door_locking_reperform";
  static Pipeline::Config config(const ExperimentOptions& o) {
    LirfPipelineConfig c = door_task_detail::config<envs::DoorLock>(o);
    c.task_reward.retries = AttemptFeature<History<envs::DoorLock, 2>>::cap;
    c.irf_refresh.reperformed_outcomes = false;
    return c;
  }
  using Expert = door_task_detail::Expert<envs::DoorLock, World>;
  using ScriptedProbe = OnNewestFrame<envs::DoorLockScriptedProbe, 2>;
  using Outcomes = LatchOutcomes;
};

// The appendix's control task: success is a closed door, which the single-frame D sees, so VICE
// alone should solve it and LIRF should not lose it. The door's settings at a quarter of its
// stage-4 budget.
struct DoorClosingTask {
  using World = door_task_detail::World<envs::DoorClose>;
  using Pipeline = LirfPipeline<World>;
  static constexpr const char* name = "door_closing";
  static Pipeline::Config config(const ExperimentOptions& o) {
    LirfPipelineConfig c = door_task_detail::config<envs::DoorClose>(o);
    c.lirf_steps = scaled(200'000, o.scale);
    c.task.buffer_size = std::max(c.vice_steps, c.lirf_steps);
    c.lirf_task->buffer_size = c.task.buffer_size;
    return c;
  }
  using Expert = door_task_detail::Expert<envs::DoorClose>;
  using ScriptedProbe = OnNewestFrame<envs::DoorLockScriptedProbe, 2>;
};

}  // namespace lirf
