#include <doctest/doctest.h>

#include <set>
#include <string>
#include <vector>

#include "lirf/envs/bullet/blocks.hpp"

using lirf::Rng;
using lirf::envs::WeightedBlocks;
using lirf::envs::WeightedBlocksExpert;
using lirf::envs::WeightedBlocksScriptedProbe;
using State = WeightedBlocks::State;

namespace {

// The task action that picks block `from` and places it on block `onto`, read off the state.
WeightedBlocks::Action pick_onto(const State& s, int from, int onto) {
  const auto u = [](double v) { return lirf::Scalar(v / WeightedBlocks::workspace); };
  const auto &f = s.blocks[from].origin, &o = s.blocks[onto].origin;
  return {u(f[0]), u(f[1]), u(o[0]), u(o[1])};
}

// Builds a tower on `bottom` with `middle` and then `top` through the pick-and-place primitive.
lirf::Scalar stack(WeightedBlocks& w, int bottom, int middle, int top) {
  w.step(pick_onto(w.state(), middle, bottom));
  return w.step(pick_onto(w.state(), top, middle)).reward;
}

int slot_of(const State& s, int block) {
  for (int k = 0; k < WeightedBlocks::num_blocks; ++k)
    if (s.order[k] == block) return k;
  return -1;
}

// Runs the scripted probe for the probe horizon and says whether the tower still stands.
bool survives_scripted_probe(WeightedBlocks& w, Rng& rng) {
  WeightedBlocksScriptedProbe probe_policy;
  auto probe = w.probe();
  auto o = probe.reset(rng);
  probe_policy.begin_episode();
  for (int t = 0; t < WeightedBlocks::Probe::horizon; ++t)
    o = probe.step(probe_policy.act(o, rng, true)).observation;
  return w.standing();
}

}  // namespace

TEST_CASE("blocks scripted stacking with the heavy block at the bottom succeeds") {
  WeightedBlocks w;
  Rng rng(1);
  for (int episode = 0; episode < 10; ++episode) {
    w.reset(rng);
    const int h = w.state().heavy, l1 = (h + 1) % 3, l2 = (h + 2) % 3;
    CHECK_FALSE(w.success());
    CHECK(stack(w, h, l1, l2) == 1);
    CHECK(w.standing());
    CHECK(w.success());
  }
}

TEST_CASE("blocks heavy on top stands but is not a success") {
  WeightedBlocks w;
  Rng rng(2);
  for (int episode = 0; episode < 10; ++episode) {
    w.reset(rng);
    const int h = w.state().heavy, l1 = (h + 1) % 3, l2 = (h + 2) % 3;
    CHECK(stack(w, l1, l2, h) == 0);
    CHECK(w.standing());  // a heavy top is statically stable: only a poke tells
    CHECK_FALSE(w.success());
  }
}

TEST_CASE("blocks expert builds the tower from random layouts") {
  WeightedBlocks w;
  WeightedBlocksExpert expert;
  Rng rng(3);
  int successes = 0;
  const int episodes = 50;
  for (int e = 0; e < episodes; ++e) {
    w.reset(rng);
    for (int t = 0; t < WeightedBlocks::horizon; ++t) w.step(expert.act(w, rng));
    successes += w.success();
  }
  CHECK(successes >= 49);
}

TEST_CASE("blocks expert rebuilds a tower with the heavy block on top") {
  WeightedBlocks w;
  WeightedBlocksExpert expert;
  Rng rng(4);
  int successes = 0;
  for (int e = 0; e < 10; ++e) {
    w.restore(w.sample_tower(rng, 2));
    for (int t = 0; t < WeightedBlocks::horizon; ++t) w.step(expert.act(w, rng));
    successes += w.success();
  }
  CHECK(successes >= 9);
}

TEST_CASE("blocks scripted probe topples heavy-on-top towers and spares heavy-at-bottom ones") {
  WeightedBlocks w;
  Rng rng(5);
  const int towers = 50;
  int toppled_bad = 0, toppled_good = 0;
  for (int i = 0; i < towers; ++i) {
    w.restore(w.sample_tower(rng, 2));
    REQUIRE(w.standing());
    toppled_bad += !survives_scripted_probe(w, rng);
    w.restore(w.sample_success(rng));
    REQUIRE(w.success());
    toppled_good += !survives_scripted_probe(w, rng);
  }
  MESSAGE("toppled: heavy on top ", toppled_bad, "/", towers, ", heavy at bottom ", toppled_good,
          "/", towers);
  CHECK(toppled_bad >= 45);
  CHECK(toppled_good <= 5);
}

TEST_CASE("blocks scripted probe spares towers built by the expert") {
  WeightedBlocks w;
  WeightedBlocksExpert expert;
  Rng rng(6);
  int built = 0, spared = 0;
  for (int e = 0; e < 20; ++e) {
    w.reset(rng);
    for (int t = 0; t < WeightedBlocks::horizon; ++t) w.step(expert.act(w, rng));
    if (!w.success()) continue;
    ++built;
    spared += survives_scripted_probe(w, rng);
    CHECK(w.success() == w.standing());  // a poke cannot reorder a tower
  }
  CHECK(built >= 19);
  CHECK(spared >= built - 2);
}

TEST_CASE("blocks poking high reverses which towers fall") {
  WeightedBlocks w;
  Rng rng(7);
  int toppled_bad = 0, toppled_good = 0;
  for (int i = 0; i < 20; ++i) {
    const auto poke = WeightedBlocks::poke_action(0.11, rng.uniform(-3.14, 3.14), 0.1);
    w.restore(w.sample_tower(rng, 2));
    w.probe().step(poke);
    toppled_bad += !w.standing();
    w.restore(w.sample_success(rng));
    w.probe().step(poke);
    toppled_good += !w.standing();
  }
  CHECK(toppled_good >= 18);  // the light top block flies off
  CHECK(toppled_bad <= 4);    // the heavy top block hardly moves
}

TEST_CASE("blocks observations alias towers that differ only in the heavy block") {
  WeightedBlocks w;
  Rng rng(8);
  for (int i = 0; i < 5; ++i) {
    State s = w.sample_success(rng);
    s.revealed = {false, false, false};  // nothing hefted yet
    std::vector<WeightedBlocks::Observation> seen;
    for (int h = 0; h < 3; ++h) {
      s.heavy = h;
      seen.push_back(w.restore(s));
      CHECK(w.observe() == seen.back());
    }
    CHECK(seen[0] == seen[1]);
    CHECK(seen[1] == seen[2]);
    // Once a block has been hefted, its slot tells.
    s.revealed[0] = true;
    s.heavy = 0;
    const auto heavy_known = w.restore(s);
    s.heavy = 1;
    CHECK(w.restore(s) != heavy_known);
  }
}

TEST_CASE("blocks weight features stay unknown until a block is picked") {
  WeightedBlocks w;
  Rng rng(9);
  for (int e = 0; e < 5; ++e) {
    auto o = w.reset(rng);
    for (int k = 0; k < 3; ++k) CHECK(o[4 * k + 3] == -1);
    const State s = w.state();
    const int b = (s.heavy + e) % 3;
    // Heft block b and put it down in an empty corner.
    const auto& p = s.blocks[b].origin;
    const float c = 0.9f;
    o = w.step({float(p[0] / WeightedBlocks::workspace), float(p[1] / WeightedBlocks::workspace), c, c})
            .observation;
    const int k = slot_of(s, b);
    CHECK(o[4 * k + 3] == (b == s.heavy ? 1 : 0));
    CHECK(o[4 * k + 0] == doctest::Approx(c).epsilon(0.01));
    CHECK(o[4 * k + 2] == doctest::Approx(WeightedBlocks::half / WeightedBlocks::workspace).epsilon(0.02));
    for (int j = 0; j < 3; ++j)
      if (j != k) CHECK(o[4 * j + 3] == -1);
    // Picking at an empty spot changes nothing.
    CHECK(w.step({-0.9f, -0.9f, 0.0f, 0.0f}).observation == o);
  }
}

TEST_CASE("blocks slot order is shuffled at every reset and kept by restore") {
  WeightedBlocks w;
  Rng rng(10);
  std::set<std::array<int, 3>> orders;
  for (int e = 0; e < 30; ++e) {
    const auto o = w.reset(rng);
    const State s = w.state();
    orders.insert(s.order);
    for (int k = 0; k < 3; ++k)  // slot k shows block order[k]
      CHECK(o[4 * k] == doctest::Approx(s.blocks[s.order[k]].origin[0] / WeightedBlocks::workspace));
    State t = s;
    t.order = {s.order[2], s.order[0], s.order[1]};
    w.restore(t);
    CHECK(w.state().order == t.order);
  }
  CHECK(orders.size() == 6);
}

TEST_CASE("blocks restore then replay is bit identical") {
  const std::vector<WeightedBlocks::Action> actions = {
      {0.1f, 0.2f, -0.3f, 0.4f}, {0.5f, -0.5f, 0.0f, 0.0f}, {-0.2f, 0.1f, 0.6f, -0.6f}};
  const auto run = [&](WeightedBlocks& w) {
    std::vector<WeightedBlocks::Observation> out;
    WeightedBlocksExpert expert(0.0);
    Rng rng(11);
    for (int t = 0; t < 2; ++t) out.push_back(w.step(expert.act(w, rng)).observation);
    for (const auto& a : actions) out.push_back(w.step(a).observation);
    out.push_back(w.probe().step(WeightedBlocks::poke_action(0.015, 1.0, 0.5)).observation);
    out.push_back(w.probe().step(WeightedBlocks::poke_action(0.06, -2.0, 0.3)).observation);
    return out;
  };
  WeightedBlocks w;
  Rng rng(12);
  w.reset(rng);
  w.step(WeightedBlocksExpert().act(w, rng));  // mid-episode, not just after a reset
  const State s = w.state();
  const auto first = run(w);
  const State end = w.state();
  w.restore(s);
  CHECK(w.state() == s);
  CHECK(run(w) == first);
  CHECK(w.state() == end);
  // A second world object, restored from the same state, agrees too.
  WeightedBlocks other;
  other.restore(s);
  CHECK(run(other) == first);
  // Restored just before a poke, the poke replays too.
  const State before_poke = w.state();
  const auto poked = w.probe().step(WeightedBlocks::poke_action(0.03, 0.5, 0.4)).observation;
  w.restore(before_poke);
  CHECK(w.probe().step(WeightedBlocks::poke_action(0.03, 0.5, 0.4)).observation == poked);
  // Same seed and same actions from reset: the same trajectory.
  WeightedBlocks a, b;
  Rng ra(13), rb(13);
  CHECK(a.reset(ra) == b.reset(rb));
  for (const auto& act : actions) CHECK(a.step(act).observation == b.step(act).observation);
}

TEST_CASE("blocks reject a NaN action and clip out-of-range ones") {
  WeightedBlocks w;
  Rng rng(14);
  w.reset(rng);
  const State s = w.state();
  try {
    w.step({0.0f, 0.0f, std::nanf(""), 0.0f});
    FAIL("no throw");
  } catch (const lirf::Error& e) {
    CHECK(std::string(e.what()).find("action[2] (place x)") != std::string::npos);
    CHECK(e.value() == "nan");
  }
  CHECK_THROWS_AS(w.probe().step({0.0f, INFINITY, 0.0f}), lirf::Error);
  CHECK(w.state() == s);  // a rejected action does nothing
  // A block at the pick point, a place point far outside the tray: clipped to the edge.
  const auto& p = s.blocks[0].origin;
  const float px = float(p[0] / WeightedBlocks::workspace), py = float(p[1] / WeightedBlocks::workspace);
  const auto clipped = w.step({px, py, 7.0f, -3.0f}).observation;
  w.restore(s);
  CHECK(w.step({px, py, 1.0f, -1.0f}).observation == clipped);
}

TEST_CASE("blocks sampled successes succeed and survive a gentle poke") {
  WeightedBlocks w;
  Rng rng(15);
  std::set<float> xs;
  for (int i = 0; i < 50; ++i) {
    const State s = w.sample_success(rng);
    CHECK(WeightedBlocks::success(s));
    const auto o = w.restore(s);
    xs.insert(o[0]);
    CHECK(w.success());
    w.probe().step(WeightedBlocks::poke_action(0.04, rng.uniform(-3.0, 3.0), 0.05));
    CHECK(w.success());
    // A presented tower: the robot has picked none of its blocks, so no weight is known.
    for (int b = 0; b < WeightedBlocks::num_blocks; ++b) CHECK(WeightedBlocks::weight_feature(s, b) == -1);
  }
  CHECK(xs.size() == 50);  // varied examples
}

TEST_CASE("blocks towers sampled as hefted show the upper blocks' weights, and frames show none") {
  WeightedBlocks w;
  Rng rng(16);
  for (int i = 0; i < 20; ++i) {
    const State s = w.sample_tower(rng, 0, WeightedBlocks::TowerWeights::hefted);
    const auto t = WeightedBlocks::tower(s).value();
    CHECK(WeightedBlocks::weight_feature(s, t[1]) == 0);  // placed by the robot: light
    CHECK(WeightedBlocks::weight_feature(s, t[2]) == 0);
    w.restore(s);
    const auto f = lirf::frame(w);
    const auto o = w.observe();
    for (int k = 0; k < WeightedBlocks::num_blocks; ++k) {
      CHECK(f[4 * k + 3] == -1);  // the classifier's frame carries no weight
      CHECK(f.segment<3>(4 * k) == o.segment<3>(4 * k));
      CHECK(w.probe().observe()[4 * k + 3] == -1);  // nor does the probe's observation
    }
  }
}

TEST_CASE("blocks restore rejects an invalid state") {
  WeightedBlocks w;
  Rng rng(16);
  const State good = w.sample_success(rng);
  State s = good;
  s.heavy = 3;
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
  s = good;
  s.order = {0, 0, 1};
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
  s = good;
  s.blocks[1].origin[2] = std::nanf("");
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
  s = good;
  s.blocks[2].basis[0] = 2;  // not a rotation
  CHECK_THROWS_AS(w.restore(s), lirf::Error);
  const auto o = w.restore(good);
  CHECK(o == w.observe());
  CHECK(w.state() == good);
}
