#pragma once
// Stage 3 of LIRF (Alg. 1 line 3): the interactive reward function pi_R, an SAC policy of its
// own in the world's probe view, trained in the IRF POMDP:
//   - each episode starts from an actionable example sigma in P or N (alternately: balanced),
//     restored into the world; the probe is reset (which moves only the robot);
//   - pi_R acts through the probe; after each probe step the classifier D judges o_t, the
//     task-view frame of the world the probe is changing (pi_R itself sees the probe's view);
//   - it is paid Eq. 1:  log D(o_t) if sigma in P,  log(1 - D(o_t)) if sigma in N;
//   - the episode ends after the probe's horizon (a true end: nothing is bootstrapped past it).
// pi_R thus learns to act so that the last frame o* reveals the hidden label of sigma.
//
// IrfPomdp makes that POMDP an ordinary Environment and IrfReward is its RewardSource, so the
// SAC machinery (lirf::train) trains pi_R unchanged. D is not trained here: Alg. 1 reuses the
// stage-1 classifier and only reads it on o*.
//
// Positive examples between episodes. By default (RestoreExamples) each episode restores the
// example as it was handed over, and nothing reads ground truth. ReplaceDestroyedExamples
// instead keeps each example as the probe left it and, when the probe destroyed it, replaces
// it with a fresh sample_success() draw and counts it (the paper's "actionable positives
// consumed"); it stands for the person who hands examples over and reads success() for that
// count only.
#include <algorithm>
#include <concepts>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/reward/classifier.hpp"
#include "lirf/reward/probe.hpp"
#include "lirf/rl/loop.hpp"

namespace lirf {

// Eq. 1, one step: the reward for frame o_t when sigma was drawn from P (positive) or N.
template <class C, class O>
  requires Classifier<C, O>
Scalar irf_reward(const C& d, const O& o, bool positive) {
  return positive ? log_probability(d, o) : log_one_minus_probability(d, o);
}

// Default keeper: examples are restored as handed over; no ground truth is read.
struct RestoreExamples {
  static constexpr bool reads_ground_truth = false;
  template <class World, class State>
  void after_positive(World&, State&, Rng&) {}
  long replaced() const { return 0; }
};

// GROUND TRUTH (example bookkeeping only): the example is what the probe left; a destroyed one is
// replaced by a fresh sample_success() draw and counted.
struct ReplaceDestroyedExamples {
  static constexpr bool reads_ground_truth = true;
  template <ActionableEnvironment World>
  void after_positive(World& world, typename World::State& example, Rng& rng) {
    if (world.success()) {
      example = world.state();
    } else {
      example = world.sample_success(rng);
      ++replaced_;
    }
  }
  long replaced() const { return replaced_; }
  long replaced_ = 0;
};

struct IrfReport {
  long episodes = 0;            // finished IRF episodes
  long positive_episodes = 0;   // of which started from P
  long positives_replaced = 0;  // destroyed examples replaced (ReplaceDestroyedExamples only)
};

// The IRF POMDP as an Environment. Holds a reference to the world (which must outlive it) and a
// probe view onto it, taken afresh after every restore: a world that rebuilds itself on restore
// (the Bullet worlds do) may invalidate an older view.
template <InteractiveEnvironment World, class Keeper = RestoreExamples>
class IrfPomdp {
 public:
  using Probe = ProbeOf<World>;
  using State = typename World::State;
  using Observation = typename Probe::Observation;
  using Action = typename Probe::Action;
  static constexpr int horizon = Probe::horizon;

  IrfPomdp(World& world, std::vector<State> positives, std::vector<State> negatives, Keeper keeper = {})
      : world_(world), probe_(std::in_place, world.probe()), p_(std::move(positives)), n_(std::move(negatives)),
        keeper_(std::move(keeper)) {
    require(!p_.empty(), "IrfPomdp", "need at least one positive example", p_.size());
    require(!n_.empty(), "IrfPomdp", "need at least one negative example", n_.size());
  }

  Observation reset(Rng& rng) {
    settle(rng);
    positive_ = started_ % 2 == 0;  // P, N, P, N, ...: exactly balanced
    const std::vector<State>& set = positive_ ? p_ : n_;
    index_ = static_cast<std::size_t>(rng.index(set.size()));
    world_.restore(set[index_]);
    probe_.emplace(world_.probe());
    ++started_;
    started_positive_ += positive_ ? 1 : 0;
    pending_ = positive_;
    steps_ = 0;
    return probe_->reset(rng);
  }
  // The last probe step is terminal: Eq. 1 is a finite sum over the IRF episode, and
  // bootstrapping past it would regress on the value of a state no episode ever continues from
  // (with SAC this drives the critic up without bound on short probe horizons).
  Step<Observation> step(const Action& a) {
    ++steps_;
    Step<Observation> s = probe_->step(a);
    s.terminal = s.terminal || steps_ >= horizon;
    return s;
  }
  Observation observe() const { return probe_->observe(); }

  // The label of the current episode's sigma: where it was drawn from, not ground truth.
  bool positive() const { return positive_; }
  // frame(irf) is the task-view frame of the world the probe acts on.
  const World& base() const { return world_; }
  World& base() { return world_; }

  // Hands the last positive example to the keeper (reset does this; call once after training).
  void settle(Rng& rng) {
    if (pending_ && steps_ > 0) keeper_.after_positive(world_, p_[index_], rng);
    pending_ = false;
  }

  // Counts finished episodes: one just reset and not yet stepped does not count.
  IrfReport report() const {
    const bool fresh = started_ > 0 && steps_ == 0;
    IrfReport r;
    r.episodes = started_ - (fresh ? 1 : 0);
    r.positive_episodes = started_positive_ - (fresh && positive_ ? 1 : 0);
    r.positives_replaced = keeper_.replaced();
    return r;
  }
  const std::vector<State>& positives() const { return p_; }
  const std::vector<State>& negatives() const { return n_; }
  const Keeper& keeper() const { return keeper_; }

 private:
  World& world_;
  std::optional<Probe> probe_;
  std::vector<State> p_, n_;
  Keeper keeper_;
  bool positive_ = false, pending_ = false;
  std::size_t index_ = 0;
  long started_ = 0, started_positive_ = 0;
  int steps_ = 0;
};

// Eq. 1 as a RewardSource on an IrfPomdp.
template <class C>
class IrfReward {
 public:
  explicit IrfReward(const C& d) : d_(d) {}
  template <class Irf>
    requires requires(const Irf& e) { { e.positive() } -> std::same_as<bool>; } && Classifier<C, FrameOf<Irf>>
  Scalar reward(Irf& irf, const Step<typename Irf::Observation>&, int, bool) const {
    return irf_reward(d_, frame(irf), irf.positive());
  }

 private:
  const C& d_;
};

template <class State>
struct IrfResult {
  IrfReport report;
  std::vector<State> positives;  // P after training (changed only by ReplaceDestroyedExamples)
};

// Stage 3 as one call: trains `probe_agent` (pi_R) for `steps` probe steps in the IRF POMDP
// built from P and N, against Eq. 1 with the (fixed) classifier d.
template <InteractiveEnvironment World, class A, class C, class Keeper = RestoreExamples,
          class OnEpisode = NoCallback>
  requires Agent<A, IrfPomdp<World, Keeper>> && Classifier<C, FrameOf<World>>
IrfResult<typename World::State> train_irf(World& world, A& probe_agent, const C& d,
                                              std::vector<typename World::State> positives,
                                              std::vector<typename World::State> negatives, long steps, Rng& rng,
                                              Keeper keeper = {}, OnEpisode&& on_episode = {}) {
  IrfPomdp<World, Keeper> irf(world, std::move(positives), std::move(negatives), std::move(keeper));
  IrfReward<C> reward(d);
  train(irf, probe_agent, reward, steps, rng, std::forward<OnEpisode>(on_episode));
  irf.settle(rng);
  return {irf.report(), irf.positives()};
}

// ---- Evaluation (ground truth; never used for learning) -------------------------------------

struct IrfEvaluation {
  double accuracy = 0;           // Table 2: the judge's claim against the ground-truth label of sigma
  double positive_accuracy = 0;  // on successful sigma (true positive rate)
  double negative_accuracy = 0;  // on failed sigma (true negative rate)
  int positives = 0, negatives = 0;  // ground-truth counts among the examples
  int positives_destroyed = 0;   // successful sigma that were no longer successes after pi_R
  double mean_d_positive = 0, mean_d_negative = 0;  // mean D(o*) per ground-truth class
};

namespace irf_detail {
// Counts one classification at a time and turns the counts into an IrfEvaluation.
struct Tally {
  IrfEvaluation e;
  int right_pos = 0, right_neg = 0;
  double sum_pos = 0, sum_neg = 0;

  void add(bool label, Scalar p, const Judge& judge) {
    if (label) {
      ++e.positives;
      right_pos += judge.claims_success(p);
      sum_pos += p;
    } else {
      ++e.negatives;
      right_neg += !judge.claims_success(p);
      sum_neg += p;
    }
  }
  IrfEvaluation finish() const {
    IrfEvaluation r = e;
    const int n = r.positives + r.negatives;
    r.accuracy = n > 0 ? double(right_pos + right_neg) / n : 0.0;
    r.positive_accuracy = r.positives > 0 ? double(right_pos) / r.positives : 0.0;
    r.negative_accuracy = r.negatives > 0 ? double(right_neg) / r.negatives : 0.0;
    r.mean_d_positive = r.positives > 0 ? sum_pos / r.positives : 0.0;
    r.mean_d_negative = r.negatives > 0 ? sum_neg / r.negatives : 0.0;
    return r;
  }
};
}  // namespace irf_detail

// Classifies each example by running pi_R from it and judging the run (probe.hpp), as the
// paper's Metrics section defines; the label is the world's success() at sigma.
template <InteractiveEnvironment World, class ProbePolicy, class C>
  requires PolicyFor<ProbePolicy, ProbeOf<World>> && Classifier<C, FrameOf<World>>
IrfEvaluation evaluate_irf(World& world, ProbePolicy& pi_r, const C& d,
                           const std::vector<typename World::State>& examples, Rng& rng, const Judge& judge = {}) {
  require(!examples.empty(), "evaluate_irf", "no examples to classify", examples.size());
  judge.validate("evaluate_irf");
  irf_detail::Tally tally;
  for (const auto& sigma : examples) {
    world.restore(sigma);
    const bool label = world.success();
    tally.add(label, probe_verdict(world, pi_r, d, rng, judge), judge);
    if (label) tally.e.positives_destroyed += !world.success();
  }
  return tally.finish();
}

// The passive baseline: D on the frame of sigma itself, no interaction, at the judge's threshold
// (its verdict and mode do not apply: there is no probe). Under state aliasing this cannot beat
// chance on aliased pairs.
template <ActionableEnvironment World, class C>
  requires Classifier<C, FrameOf<World>>
IrfEvaluation evaluate_single_frame(World& world, const C& d, const std::vector<typename World::State>& examples,
                                    const Judge& judge = {}) {
  require(!examples.empty(), "evaluate_single_frame", "no examples to classify", examples.size());
  judge.validate("evaluate_single_frame");
  irf_detail::Tally tally;
  for (const auto& sigma : examples) {
    world.restore(sigma);
    tally.add(world.success(), d.probability(frame(world)), judge);
  }
  return tally.finish();
}

}  // namespace lirf
