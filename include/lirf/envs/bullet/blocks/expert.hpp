#pragma once
// WeightedBlocksExpert: the blocks' scripted task controller, with privileged (ground-truth)
// access.
#include <array>
#include <cmath>
#include <cstdint>

#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/envs/bullet/blocks/world.hpp"

namespace lirf::envs {

// The scripted task controller (GAIfO's demonstrator): reads the privileged state, so it knows
// the heavy block, and builds the tower on it: clear whatever is on or under the heavy block,
// then put a light block on top of the tower, twice. Once the tower stands it picks nothing.
class WeightedBlocksExpert {
 public:
  using World = WeightedBlocks;
  using Action = World::Action;
  // Placements are off the target by up to `jitter` metres, so demonstrations vary.
  explicit WeightedBlocksExpert(double jitter = 0.003) : jitter_(jitter) {}

  Action act(const World& w, Rng& rng) const {
    const World::State s = w.state();
    const auto& h = s.blocks[s.heavy];
    const double level_tol = 0.01, stack_tol = 0.015;
    if (World::success(s)) return noop(s, rng);
    // The heavy block must stand on the table with nothing but a neat tower above it.
    if (std::abs(h.origin[2] - World::half) > level_tol) {
      const int b = World::topmost_at(s, h.origin[0], h.origin[1], World::pick_tolerance, -1);
      return move_to_free_spot(s, b, rng);
    }
    // Follow the neat tower up from the heavy block.
    int top = s.heavy, height = 1;
    std::array<bool, World::num_blocks> in_tower{};
    in_tower[s.heavy] = true;
    for (bool grew = true; grew;) {
      grew = false;
      for (int b = 0; b < World::num_blocks; ++b) {
        const auto &t = s.blocks[top], &c = s.blocks[b];
        if (!in_tower[b] && World::distance_xy(c, t.origin[0], t.origin[1]) < stack_tol &&
            std::abs(c.origin[2] - t.origin[2] - 2 * World::half) < level_tol) {
          in_tower[b] = true;
          top = b;
          ++height;
          grew = true;
        }
      }
    }
    const auto& t = s.blocks[top];
    // Something askew on the tower's top goes away first.
    const int above = World::topmost_at(s, t.origin[0], t.origin[1], World::pick_tolerance, -1);
    if (above >= 0 && !in_tower[above]) return move_to_free_spot(s, above, rng);
    // Put a free light block on the tower (a random one, for varied demonstrations).
    std::array<int, World::num_blocks> free{};
    int n = 0;
    for (int b = 0; b < World::num_blocks; ++b)
      if (!in_tower[b] && World::topmost_at(s, s.blocks[b].origin[0], s.blocks[b].origin[1],
                                            World::pick_tolerance, -1) == b)
        free[n++] = b;
    if (n == 0 || height >= World::num_blocks) return noop(s, rng);
    const int b = free[rng.index(static_cast<std::uint64_t>(n))];
    return action(s.blocks[b].origin[0], s.blocks[b].origin[1],
                  t.origin[0] + rng.uniform(-jitter_, jitter_),
                  t.origin[1] + rng.uniform(-jitter_, jitter_));
  }

 private:
  static Action action(double pick_x, double pick_y, double place_x, double place_y) {
    const auto u = [](double v) { return Scalar(v / World::workspace); };
    return {u(pick_x), u(pick_y), u(place_x), u(place_y)};
  }
  // A random spot on the table well away from every block.
  static std::array<double, 2> free_spot(const World::State& s, Rng& rng) {
    std::array<std::array<double, 2>, 49> spots{};
    int n = 0;
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j) {
        const double x = 0.06 * i, y = 0.06 * j;
        bool clear = true;
        for (const auto& b : s.blocks) clear = clear && World::distance_xy(b, x, y) > 0.09;
        if (clear) spots[n++] = {x, y};
      }
    return n ? spots[rng.index(static_cast<std::uint64_t>(n))] : std::array<double, 2>{0.2, 0.2};
  }
  Action move_to_free_spot(const World::State& s, int b, Rng& rng) const {
    const auto spot = free_spot(s, rng);
    return action(s.blocks[b].origin[0], s.blocks[b].origin[1], spot[0], spot[1]);
  }
  // Picking at an empty spot leaves the world as it is.
  static Action noop(const World::State& s, Rng& rng) {
    const auto spot = free_spot(s, rng);
    return action(spot[0], spot[1], spot[0], spot[1]);
  }

  double jitter_;
};

}  // namespace lirf::envs
