#pragma once
// WeightedBlocksScriptedProbe: the blocks' scripted probe, the paper's "Manual IRF" baseline.
#include <numbers>

#include "lirf/core/concepts.hpp"
#include "lirf/core/random.hpp"
#include "lirf/envs/bullet/blocks/world.hpp"

namespace lirf::envs {

// The paper's Manual IRF for block stacking: poke the base of the tower once with a fixed
// magnitude in a random direction, then watch. It uses nothing but its own clock.
class WeightedBlocksScriptedProbe {
 public:
  using Observation = WeightedBlocks::Probe::Observation;
  using Action = WeightedBlocks::Probe::Action;
  // Below the centre of the bottom block; the impulse sits inside the window that topples
  // light-based towers and leaves heavy-based ones standing (see docs/design.md, 'Physics facts
  // the worlds rely on'; tests/envs/test_blocks.cpp checks that it separates them).
  static constexpr double height = 0.015, impulse = 0.35;

  void begin_episode() { t_ = 0; }
  // A poke direction has no mode: `deterministic` does not change it.
  Action act(const Observation&, Rng& rng, bool /*deterministic*/) {
    const double angle = rng.uniform(-std::numbers::pi, std::numbers::pi);
    return WeightedBlocks::poke_action(height, angle, t_++ == 0 ? impulse : 0.0);
  }

 private:
  int t_ = 0;
};

static_assert(Policy<WeightedBlocksScriptedProbe, WeightedBlocks::Probe::Observation,
                     WeightedBlocks::Probe::Action>);

}  // namespace lirf::envs
