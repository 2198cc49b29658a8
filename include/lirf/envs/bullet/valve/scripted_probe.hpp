#pragma once
// ScrewValveScriptedProbe: the valve's scripted probe, the paper's "Manual IRF" baseline.
#include "lirf/core/concepts.hpp"
#include "lirf/core/random.hpp"
#include "lirf/envs/bullet/valve/gait.hpp"
#include "lirf/envs/bullet/valve/world.hpp"

namespace lirf::envs {

// The paper's Manual IRF for screwing ("hand-coded unscrewing behaviour"): the gait run
// counter-clockwise from the rest pose. A loose valve turns back by a clearly visible angle, a
// tight one does not move. The cycle is timed to end on a sweep, so that the last frames of a
// history show a loose valve still turning. It uses nothing but its own clock.
class ScrewValveScriptedProbe {
 public:
  using Observation = ScrewValve::Probe::Observation;
  using Action = ScrewValve::Probe::Action;

  void begin_episode() { t_ = 0; }
  Action act(const Observation&, Rng&, bool /*deterministic*/) {
    return ScrewValveGait::action(t_++ - (ScrewValve::Probe::horizon - 1), -1);
  }

 private:
  int t_ = 0;
};

static_assert(Policy<ScrewValveScriptedProbe, ScrewValve::Probe::Observation,
                     ScrewValve::Probe::Action>);

}  // namespace lirf::envs
