#pragma once
// Stage 1 of LIRF (Alg. 1 line 1): VICE (Fu et al. 2018). The task policy pi_T^0 is trained by
// SAC against the classifier reward while the classifier keeps training on the policy's own
// frames as negatives, so D chases the policy and the policy chases D.
//
// Vice<Net> is a RewardSource: each step it judges frame(env), stores that frame as a negative
// and, every `train_every` steps, runs `train_steps` classifier updates. train_vice() seeds the
// positives (restore sigma in P, take frame(env)) and runs lirf::train.
//
// Defaults: one classifier step per 10 environment steps, batch 256. SAC makes one update per
// step; a classifier that moves ten times slower than the critic keeps the reward the critic
// fits nearly stationary (the replay stores rewards as they were paid, not as D would pay them
// now), while still tracking the policy over a few thousand steps.
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/reward/classifier.hpp"
#include "lirf/rl/loop.hpp"

namespace lirf {

// What VICE pays the policy for a frame o with D(o) = sigmoid(f(o)).
enum class ViceRewardKind {
  logit,            // f(o) = log D - log(1 - D): VICE's own reward
  log_probability,  // log D(o)
  probability,      // D(o), bounded in (0, 1)
};

inline const char* enum_name(ViceRewardKind k) {
  switch (k) {
    case ViceRewardKind::logit: return "logit";
    case ViceRewardKind::log_probability: return "log_probability";
    case ViceRewardKind::probability: return "probability";
  }
  return "?";
}

struct ViceConfig {
  ClassifierConfig classifier;
  ViceRewardKind reward = ViceRewardKind::logit;
  int train_every = 10;   // environment steps between classifier rounds
  int train_steps = 1;    // classifier updates per round

  void validate() const {
    classifier.validate();
    require(train_every > 0, "ViceConfig", "train_every must be positive", train_every);
    require(train_steps >= 0, "ViceConfig", "train_steps must be >= 0", train_steps);
    const int k = static_cast<int>(reward);
    require(k >= 0 && k <= 2, "ViceConfig", "reward must be a ViceRewardKind", k);
  }

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<ViceConfig>() == 4, "ViceConfig has another field: add it to visit_fields");
    v("classifier", classifier);
    v("reward", reward);
    v("train_every", train_every);
    v("train_steps", train_steps);
  }
};

template <Network Net>
class Vice {
 public:
  using ClassifierType = SuccessClassifier<Net>;
  using Frame = typename ClassifierType::Observation;
  static constexpr int frame_dim = ClassifierType::in_dim;

  // The classifier's parameters come from `rng`; its training stream is split off it.
  Vice(const ViceConfig& cfg, Rng& rng) : cfg_((cfg.validate(), cfg)), d_(cfg.classifier, rng), rng_(rng.split()) {}

  // Positive frames from actionable examples: restore each sigma and judge what it looks like.
  template <ActionableEnvironment Env>
    requires std::same_as<FrameOf<Env>, Frame>
  void add_positives(Env& env, const std::vector<typename Env::State>& positives) {
    require(!positives.empty(), "Vice::add_positives", "need at least one positive example", positives.size());
    for (const auto& s : positives) {
      env.restore(s);
      d_.add_positive(frame(env));
    }
  }

  // RewardSource: the policy's frame becomes a negative, and pays what D makes of it.
  template <Environment Env>
    requires std::same_as<FrameOf<Env>, Frame>
  Scalar reward(Env& env, const Step<typename Env::Observation>&, int, bool) {
    const Frame f = frame(env);
    d_.add_negative(f);
    if (++steps_ % cfg_.train_every == 0 && d_.positives().size() > 0)
      for (int k = 0; k < cfg_.train_steps; ++k) d_.train_step(rng_);
    return pay(f);
  }

  Scalar pay(const Frame& f) const {
    const Scalar logit = d_.logit(f);
    switch (cfg_.reward) {
      case ViceRewardKind::logit: return logit;
      case ViceRewardKind::log_probability: return log_sigmoid(logit);
      case ViceRewardKind::probability: return sigmoid(logit);
    }
    return logit;
  }

  const ClassifierType& classifier() const { return d_; }
  ClassifierType& classifier() { return d_; }
  const ViceConfig& config() const { return cfg_; }
  long steps() const { return steps_; }

 private:
  ViceConfig cfg_;
  ClassifierType d_;
  Rng rng_;
  long steps_ = 0;
};

// Stage 1 as one call: seeds D's positives from P and trains `agent` (pi_T^0) for `steps`
// environment steps against the VICE reward. Never reads success().
template <ActionableEnvironment Env, Agent<Env> A, Network Net, class OnEpisode = NoCallback>
  requires std::same_as<FrameOf<Env>, typename Vice<Net>::Frame>
void train_vice(Env& env, A& agent, Vice<Net>& vice, const std::vector<typename Env::State>& positives, long steps,
                Rng& rng, OnEpisode&& on_episode = {}) {
  vice.add_positives(env, positives);
  train(env, agent, vice, steps, rng, std::forward<OnEpisode>(on_episode));
}

// P: n actionable success examples from the user (sample_success stands for handing them over).
template <ActionableEnvironment Env>
std::vector<typename Env::State> draw_positives(Env& env, int n, Rng& rng) {
  require(n > 0, "draw_positives", "n must be positive", n);
  std::vector<typename Env::State> p;
  p.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) p.push_back(env.sample_success(rng));
  return p;
}

}  // namespace lirf
