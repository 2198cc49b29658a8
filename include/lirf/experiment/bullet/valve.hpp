#pragma once
// The paper's D'Claw screwing experiment on the bundled motor-locked valve, as a task for
// run_experiment (protocol.hpp): examples/valve_screwing.
#include <numbers>
#include <vector>

#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/envs/bullet/valve.hpp"
#include "lirf/experiment/protocol.hpp"

namespace lirf {

struct ValveScrewingTask {
  // "The observation consists of the historical aliased valve angles and robot joint angles":
  // both policies see the last four frames (0.4 s, enough to see the valve move under the
  // fingers); the task policy also the time left, so that Eq. 2's terminal term is Markov.
  static constexpr int frames = 4;
  using World = TimeFeature<History<envs::ScrewValve, frames>, ProbeClock::none>;
  using Pipeline = LirfPipeline<World>;
  static constexpr const char* name = "valve_screwing";

  static Pipeline::Config config(const ExperimentOptions& o) {
    LirfPipelineConfig c;
    // The paper needed a single tightened screw: a probe cannot undo a tight screw, so the one
    // example serves every IRF episode. Destroyed examples would be replaced and counted
    // (replace_destroyed_positives reads ground truth for that bookkeeping only).
    c.positives = 1;
    c.replace_destroyed_positives = true;
    c.vice_steps = scaled(50'000, o.scale);  // 625 task episodes
    c.negatives = 200;
    c.negative_rollouts = NegativeRollouts::mixed;
    c.irf_steps = scaled(20'000, o.scale);   // the paper: about 20k probe steps for every IRF
    c.lirf_steps = scaled(50'000, o.scale);  // the paper: about 50k task steps for screwing
    // Alg. 1 as printed: pi_T fine-tuned from pi_T^0, D(o*) on the probe's last frame.
    c.start = LirfStart::fine_tune;
    c.task_reward.judge.verdict = IrfVerdict::final_frame;
    c.task.buffer_size = std::max(c.vice_steps, c.lirf_steps);
    c.task.learning_starts = 1000;
    c.probe.buffer_size = c.irf_steps;
    c.probe.learning_starts = 1000;
    return c;
  }

  // GAIfO's demonstrator: the clockwise gait (no privileged state needed).
  struct Expert {
    envs::ScrewValveExpert expert;
    void begin_episode() { expert.begin_episode(); }
    World::Action operator()(const World& w, Rng& rng) { return expert.act(w.base().base(), rng); }
  };
  // Loose valves a whole number of quarter turns from where a tight one stands (at 0 or 90
  // degrees, the claw at rest): the 4-prong valve then looks exactly like a tight one.
  static std::vector<World::State> aliased_negatives(World& w, Rng& rng, int n) {
    std::vector<World::State> out;
    for (int i = 0; i < n; ++i) {
      w.reset(rng);
      World::State s = envs::ScrewValve::claw_at_rest(w.state());
      s.valve_angle = btScalar(i % 2 == 0 ? 0.0 : std::numbers::pi / 2);
      s.valve_velocity = 0;
      s.engaged = false;
      out.push_back(s);
    }
    return out;
  }
  // Manual IRF: the hand-coded counter-clockwise unscrewing gait.
  using ScriptedProbe = OnNewestFrame<envs::ScrewValveScriptedProbe, frames>;
};

}  // namespace lirf
