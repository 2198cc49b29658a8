#pragma once
// The guard behind every test_experiment_guard_*.cpp: Algorithm 1's four stages, at a tiny
// budget of a bundled task's own configuration, on the task's world with a SuccessGuard at its
// core, armed throughout, must never read ground truth. And the guard must be able to fail:
// the evaluation that follows, which reads success(), throws while it is armed.
#include <doctest/doctest.h>

#include "lirf/experiment/protocol.hpp"
#include "lirf/testing.hpp"

namespace guard_test {

// Guarded is Task's world with SuccessGuard<raw world> inside the same wrappers; guard(world)
// returns that guard.
template <class Task, class Guarded, class GuardOf>
void check_stages_read_no_ground_truth(GuardOf guard) {
  using Pipeline = typename Task::Pipeline;
  using P = lirf::LirfPipeline<Guarded, typename Pipeline::TaskAgentType, typename Pipeline::ViceType,
                               typename Pipeline::ProbeAgentType>;
  lirf::ExperimentOptions o;
  o.scale = 0.002;
  auto cfg = Task::config(o);
  // The one reader of ground truth a configuration may opt into: the example keeper that
  // replaces a positive the probe destroyed (ReplaceDestroyedExamples::reads_ground_truth).
  static_assert(lirf::ReplaceDestroyedExamples::reads_ground_truth && !lirf::RestoreExamples::reads_ground_truth);
  cfg.replace_destroyed_positives = false;
  cfg.negatives = 4;  // stage 2 reads no ground truth however many; four keep the test short
  cfg.task.threads = cfg.probe.threads = 1;
  if (cfg.lirf_task) cfg.lirf_task->threads = 1;
  Guarded world;
  P lirf(world, cfg);
  auto& g = guard(world);
  {
    lirf::testing::ArmedScope armed(g);
    lirf.run();
  }
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  CHECK(g.calls() == 0);
  lirf::Rng rng(1);
  lirf::testing::ArmedScope armed(g);
  CHECK_THROWS_AS(lirf::evaluate(world, lirf.task_policy(), 1, rng), lirf::Error);
}

}  // namespace guard_test
