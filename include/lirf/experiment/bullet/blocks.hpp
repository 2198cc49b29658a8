#pragma once
// The paper's weighted block stacking experiment on the bundled Bullet blocks, as a task for
// run_experiment (protocol.hpp): examples/block_stacking.
//
// Networks as the paper's appendix gives them: Deep Sets for pi_T, both critics, pi_R and D,
// per block two layers of 128 with ReLU, the mean over the blocks, then two layers of 128.
// Positives are presented towers (no block picked, every weight unknown): the paper's towers
// are put in front of the robot. D and pi_R see no weights (WeightedBlocks::frame);
// docs/results/block_stacking.md measures VICE with a D that does (BlockStackingWeighed*).
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "lirf/core/time_feature.hpp"
#include "lirf/envs/bullet/blocks.hpp"
#include "lirf/experiment/protocol.hpp"
#include "lirf/io/csv.hpp"
#include "lirf/nn/deep_sets.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/rl/sac.hpp"

namespace lirf {

namespace blocks_task_detail {
using Blocks = envs::WeightedBlocks;

// Per block (x, y, z, w) through 4 -> 128 -> 128, ReLU, mean over the three blocks, then the
// `Extra` inputs that are not blocks (the time left, the critic's action) and 128 -> 128 -> Out.
template <int Extra, int Out>
using SetNet = DeepSets<4, Blocks::num_blocks, Extra, Mlp<4, 128, 128>, Mlp<128 + Extra, 128, 128, Out>>;

// The task policy sees the blocks and the time left (TimeFeature puts it after them).
constexpr int task_obs = 4 * Blocks::num_blocks + 1, task_act = 4;
constexpr int probe_obs = 4 * Blocks::num_blocks, probe_act = 3;
using TaskSac = Sac<task_obs, task_act, SetNet<1, 2 * task_act>, SetNet<1 + task_act, 1>>;
using ProbeSac = Sac<probe_obs, probe_act, SetNet<0, 2 * probe_act>, SetNet<probe_act, 1>>;
using SetVice = Vice<SetNet<0, 1>>;

// For measuring what the bundled world's choices do (docs/results/block_stacking.md): a D that
// sees the weights the task robot hefted, with positives presented (nothing picked) or as the
// robot itself would leave them (the upper two blocks picked).
struct WeighedFrames : Blocks {
  Observation frame() const { return observe(); }
};
struct WeighedFramesHeftedPositives : WeighedFrames {
  State sample_success(Rng& rng) const { return sample_tower(rng, 0, TowerWeights::hefted); }
};

template <class W>
using World = TimeFeature<W, ProbeClock::none>;

template <class W>
struct Task {
  using Pipeline = LirfPipeline<World<W>, TaskSac, SetVice, ProbeSac>;
  static typename Pipeline::Config config(const ExperimentOptions& o) {
    LirfPipelineConfig c;
    c.positives = 200;
    // The paper replaced every tower a probe toppled (7k over 10k IRF episodes): counted here.
    c.replace_destroyed_positives = true;
    c.vice_steps = scaled(30'000, o.scale);  // 5000 task episodes of six primitives
    c.negatives = 200;
    c.negative_rollouts = NegativeRollouts::mixed;
    c.irf_steps = scaled(20'000, o.scale);   // 10k probe episodes of two pokes, as the paper's
    c.lirf_steps = scaled(30'000, o.scale);
    c.start = LirfStart::fine_tune;          // Alg. 1 as printed
    c.task_reward.judge.verdict = IrfVerdict::final_frame;
    c.task.buffer_size = std::max(c.vice_steps, c.lirf_steps);
    c.task.learning_starts = 1000;
    c.probe.buffer_size = c.irf_steps;
    c.probe.learning_starts = 1000;
    return c;
  }
  // Presented towers with the heavy block on top: standing, and in a frame exactly like a
  // positive (the frame shows no weights); a poke topples them.
  static std::vector<typename World<W>::State> aliased_negatives(World<W>& w, Rng& rng, int n) {
    std::vector<typename World<W>::State> out;
    for (int i = 0; i < n; ++i) out.push_back(w.base().sample_tower(rng, 2, Blocks::TowerWeights::presented));
    return out;
  }
  // GAIfO's demonstrator; its discriminator judges frames, which show no weights, as the
  // paper's demonstrations ("the observations do not contain the block weights").
  struct Expert {
    envs::WeightedBlocksExpert expert;
    typename World<W>::Action operator()(const World<W>& w, Rng& rng) const { return expert.act(w.base(), rng); }
  };
};
}  // namespace blocks_task_detail

// Manual IRF for the blocks, as the appendix builds it: one poke at a random height and in a
// random direction, of a magnitude chosen by a grid search (ManualPokeSearch), then a look.
struct RandomPoke {
  using Observation = envs::WeightedBlocks::Probe::Observation;
  using Action = envs::WeightedBlocks::Probe::Action;
  explicit RandomPoke(double impulse = 0.35) : impulse(impulse) {}
  double impulse;  // N s; set by the grid search

  void begin_episode() { t_ = 0; }
  Action act(const Observation&, Rng& rng, bool /*deterministic*/) {
    const double height = rng.uniform(envs::WeightedBlocks::poke_low, envs::WeightedBlocks::poke_high);
    const double angle = rng.uniform(-std::numbers::pi, std::numbers::pi);
    return envs::WeightedBlocks::poke_action(height, angle, t_++ == 0 ? impulse : 0.0);
  }

 private:
  int t_ = 0;
};

// The appendix's grid search for Manual IRF's poke magnitude: for each magnitude, RandomPoke on
// `towers` heavy-at-bottom and `towers` heavy-on-top towers, scored by how often it leaves the
// first standing and topples the second (ground truth: this is the engineer's tuning, not
// learning). Returns the best magnitude; writes the curve as CSV when `csv` is not empty.
inline double search_poke_magnitude(Rng& rng, int towers, const std::filesystem::path& csv) {
  using Blocks = envs::WeightedBlocks;
  Blocks world;
  std::optional<CsvWriter> out;
  if (!csv.empty()) out.emplace(csv, std::vector<std::string>{"impulse", "accuracy", "stable_standing", "unstable_toppled"});
  double best = 0, best_accuracy = -1;
  for (int k = 1; k <= 20; ++k) {
    const double impulse = 0.05 * k;
    int standing = 0, toppled = 0;
    for (int i = 0; i < 2 * towers; ++i) {
      const bool stable = i % 2 == 0;
      world.restore(world.sample_tower(rng, stable ? 0 : 2, Blocks::TowerWeights::presented));
      RandomPoke poke(impulse);
      poke.begin_episode();
      auto probe = world.probe();
      auto o = probe.reset(rng);
      for (int t = 0; t < Blocks::Probe::horizon; ++t) o = probe.step(poke.act(o, rng, true)).observation;
      if (stable) standing += world.standing();
      else toppled += !world.standing();
    }
    const double accuracy = 0.5 * (double(standing) + double(toppled)) / towers;
    if (out) out->row(impulse, accuracy, double(standing) / towers, double(toppled) / towers);
    if (accuracy > best_accuracy) best = impulse, best_accuracy = accuracy;
  }
  return best;
}

struct BlockStackingTask : blocks_task_detail::Task<envs::WeightedBlocks> {
  static constexpr const char* name = "block_stacking";
  using ScriptedProbe = RandomPoke;
  static ScriptedProbe make_scripted_probe(const ExperimentOptions& o) {
    Rng rng(derive_seed(o.seed, "manual_irf/grid"));
    const auto csv = o.out.empty() ? std::filesystem::path() : o.out / "manual_irf_grid.csv";
    return RandomPoke(search_poke_magnitude(rng, 100, csv));
  }
};

// The bundled world with a D that sees hefted weights: positives presented, or hefted
// (docs/results/block_stacking.md compares VICE on the three).
struct BlockStackingWeighedTask : blocks_task_detail::Task<blocks_task_detail::WeighedFrames> {
  static constexpr const char* name = "block_stacking_weighed";
};
struct BlockStackingWeighedHeftedTask : blocks_task_detail::Task<blocks_task_detail::WeighedFramesHeftedPositives> {
  static constexpr const char* name = "block_stacking_weighed_hefted";
};

}  // namespace lirf
