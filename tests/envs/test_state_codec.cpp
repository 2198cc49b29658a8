#include <doctest/doctest.h>

#include "lirf/envs/bullet/blocks.hpp"
#include "lirf/envs/bullet/door.hpp"
#include "lirf/envs/bullet/valve.hpp"

// Checkpoints store P and N through to_vector/from_vector: a round trip must give the very
// same physical instance, and a vector of another length must be refused.
template <class World>
void round_trip(World& w, lirf::Rng& rng) {
  w.reset(rng);
  for (int t = 0; t < 3; ++t) {
    typename World::Action a;
    for (int i = 0; i < a.size(); ++i) a[i] = static_cast<float>(rng.uniform(-1, 1));
    w.step(a);
  }
  for (const auto& s : {w.state(), w.sample_success(rng)}) {
    const Eigen::VectorXd v = s.to_vector();
    CHECK(v.size() == World::State::flat_size);
    const auto back = World::State::from_vector(v);
    CHECK(back == s);
    World a, b;
    CHECK(a.restore(s) == b.restore(back));
  }
  const Eigen::VectorXd short_vector = Eigen::VectorXd::Zero(World::State::flat_size - 1);
  CHECK_THROWS_AS(World::State::from_vector(short_vector), lirf::Error);
}

TEST_CASE("world states survive the flat codec bit for bit") {
  lirf::Rng rng(5);
  lirf::envs::DoorLock door;
  round_trip(door, rng);
  lirf::envs::WeightedBlocks blocks;
  round_trip(blocks, rng);
  lirf::envs::ScrewValve valve;
  round_trip(valve, rng);
}
