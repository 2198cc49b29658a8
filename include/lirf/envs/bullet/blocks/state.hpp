#pragma once
// WeightedBlocksState: the whole physical instance of WeightedBlocks, and its flat form for
// checkpoints. A state is everything restore() needs to rebuild the world bit for bit, hidden
// variables included (which block is heavy); see blocks/world.hpp for what each part means.
#include <algorithm>
#include <array>

#include <Eigen/Core>

#include "lirf/core/error.hpp"
#include "lirf/envs/bullet/world.hpp"

namespace lirf::envs {

// WeightedBlocks::State: the world between two primitives, when every block is at rest.
struct WeightedBlocksState {
  static constexpr int num_blocks = 3;
  using BodyState = bullet::BodyState;  // pose (basis, origin) and velocities of one block

  std::array<BodyState, num_blocks> blocks{};  // by block identity
  int heavy = 0;                              // which block is heavy (hidden)
  std::array<bool, num_blocks> revealed{};    // has the block been picked (weight known)?
  std::array<int, num_blocks> order{0, 1, 2};  // observation slot k shows blocks[order[k]]
  bool operator==(const WeightedBlocksState&) const = default;

  // Flat form for checkpoints (lirf's StateCodec picks these up).
  static constexpr Eigen::Index flat_size = num_blocks * (bullet::body_state_size + 2) + 1;
  Eigen::VectorXd to_vector() const {
    bullet::FlatWriter w;
    w.put(blocks[0]); w.put(blocks[1]); w.put(blocks[2]);
    w.put(heavy); w.put(revealed); w.put(order);
    return w.finish();
  }
  static WeightedBlocksState from_vector(const Eigen::VectorXd& v) {
    bullet::FlatReader r(v, "WeightedBlocks::State::from_vector", flat_size);
    WeightedBlocksState s;
    r.get(s.blocks[0]); r.get(s.blocks[1]); r.get(s.blocks[2]);
    r.get(s.heavy); r.get(s.revealed); r.get(s.order);
    std::array<int, num_blocks> sorted = s.order;
    std::sort(sorted.begin(), sorted.end());
    if (s.heavy < 0 || s.heavy >= num_blocks || sorted != std::array<int, num_blocks>{0, 1, 2})
      throw Error("WeightedBlocks::State::from_vector", "heavy must name a block and order be a permutation",
                  to_text(s.heavy));
    return s;
  }
};

}  // namespace lirf::envs
