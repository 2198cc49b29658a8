#pragma once
// The GAIfO baseline (Torabi et al. 2018; Sec. 5, Appendix A.4.2): imitation from observation.
// A discriminator D(o, o') on consecutive frame pairs is trained to tell expert demonstrations
// (positives) from the policy's own transitions (negatives), and the policy is paid log D(o, o').
// The discriminator is a SuccessClassifier on the stacked pair [o; o'], so it trains exactly as
// VICE's classifier does (balanced batches, mixup, weight decay).
//
// The expert is whatever the user has: a callable expert(world, rng) -> action that may read
// the world (a scripted controller, as the paper's block-stacking expert), or any Policy on
// the task observations (e.g. one trained on ground-truth state). The paper gives GAIfO as many
// demonstrations as LIRF had positive IRF episodes (IrfReport::positive_episodes).
#include <utility>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/reward/classifier.hpp"
#include "lirf/rl/loop.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

struct GaifoConfig {
  ClassifierConfig discriminator;
  int train_every = 10;  // as VICE: environment steps between discriminator rounds
  int train_steps = 1;

  void validate() const {
    discriminator.validate();
    require(train_every > 0, "GaifoConfig", "train_every must be positive", train_every);
    require(train_steps >= 0, "GaifoConfig", "train_steps must be >= 0", train_steps);
  }
};

// Wraps an environment to remember the frame before each step, so a reward can judge (o, o').
// (The training loop calls begin_episode before reset, so a reward source alone cannot see the
// first frame of an episode.) Holds a reference: the environment must outlive it.
template <Environment Env>
class FramePairs {
 public:
  using Observation = typename Env::Observation;
  using Action = typename Env::Action;
  using Frame = FrameOf<Env>;
  static constexpr int horizon = Env::horizon;

  explicit FramePairs(Env& env) : env_(env), previous_(frame(env)) {}
  Observation reset(Rng& rng) {
    Observation o = env_.reset(rng);
    previous_ = frame(env_);
    return o;
  }
  Step<Observation> step(const Action& a) {
    previous_ = frame(env_);
    return env_.step(a);
  }
  Observation observe() const { return env_.observe(); }
  const Frame& previous_frame() const { return previous_; }
  const Env& base() const { return env_; }
  Env& base() { return env_; }

 private:
  Env& env_;
  Frame previous_;
};

// An expert either reads the world, or is a policy on the task's observations.
template <class X, class Env>
concept WorldExpert = requires(X& x, const Env& env, Rng& rng) {
  { x(env, rng) } -> std::convertible_to<typename Env::Action>;
};
template <class X, class Env>
concept Expert = WorldExpert<X, Env> || PolicyFor<X, Env>;

namespace gaifo_detail {
// A WorldExpert seen as a Policy, so that its demonstrations are ordinary rollouts.
template <Environment Env, WorldExpert<Env> X>
struct WorldExpertPolicy {
  using Observation = typename Env::Observation;
  using Action = typename Env::Action;
  X& expert;
  const Env& world;
  Action act(const Observation&, Rng& rng, bool) { return expert(world, rng); }
  void begin_episode() { lirf::begin_episode(expert); }
};
}  // namespace gaifo_detail

template <Network Net>
class Gaifo {
 public:
  using DiscriminatorType = SuccessClassifier<Net>;
  static_assert(Net::in_dim % 2 == 0, "the GAIfO discriminator judges stacked frame pairs [o; o']");
  static constexpr int frame_dim = Net::in_dim / 2;
  using Frame = Vec<frame_dim>;
  using Pair = Vec<Net::in_dim>;

  Gaifo(const GaifoConfig& cfg, Rng& rng) : cfg_((cfg.validate(), cfg)), d_(cfg.discriminator, rng), rng_(rng.split()) {}

  static Pair pair(const Frame& o, const Frame& o2) {
    Pair p;
    p << o, o2;
    return p;
  }

  // n expert episodes from env.reset; every transition (o, o') becomes a positive.
  template <Environment Env, Expert<Env> X>
    requires std::same_as<FrameOf<Env>, Frame>
  void collect_demonstrations(Env& env, X& expert, int n, Rng& rng) {
    require(n > 0, "Gaifo::collect_demonstrations", "n must be positive", n);
    Frame before;
    auto pairs = [&](const RolloutStep<Env>& s) {
      const Frame now = frame(env);
      if (s.t > 0) d_.add_positive(pair(before, now));
      before = now;
    };
    for (int e = 0; e < n; ++e) {
      if constexpr (WorldExpert<X, Env>) {
        gaifo_detail::WorldExpertPolicy<Env, X> policy{expert, env};
        rollout(env, policy, rng, {}, pairs);
      } else {
        rollout(env, expert, rng, {}, pairs);
      }
      ++demonstrations_;
    }
  }

  // RewardSource on FramePairs<Env>: log D(o, o'), the policy's pair stored as a negative.
  template <Environment Env>
    requires std::same_as<FrameOf<Env>, Frame>
  Scalar reward(FramePairs<Env>& env, const Step<typename Env::Observation>&, int, bool) {
    const Pair x = pair(env.previous_frame(), frame(env));
    d_.add_negative(x);
    if (++steps_ % cfg_.train_every == 0)
      for (int k = 0; k < cfg_.train_steps; ++k) d_.train_step(rng_);
    return d_.log_probability(x);
  }

  const DiscriminatorType& discriminator() const { return d_; }
  DiscriminatorType& discriminator() { return d_; }
  long demonstrations() const { return demonstrations_; }

 private:
  GaifoConfig cfg_;
  DiscriminatorType d_;
  Rng rng_;
  long steps_ = 0, demonstrations_ = 0;
};

// Trains `agent` for `steps` environment steps against the GAIfO reward. Demonstrations must have
// been collected first.
template <Environment Env, class A, Network Net, class OnEpisode = NoCallback>
  requires Agent<A, FramePairs<Env>> && std::same_as<FrameOf<Env>, typename Gaifo<Net>::Frame>
void train_gaifo(Env& env, A& agent, Gaifo<Net>& gaifo, long steps, Rng& rng, OnEpisode&& on_episode = {}) {
  require(gaifo.discriminator().positives().size() > 0, "train_gaifo", "collect demonstrations first",
          gaifo.demonstrations());
  FramePairs<Env> pairs(env);
  train(pairs, agent, gaifo, steps, rng, std::forward<OnEpisode>(on_episode));
}

}  // namespace lirf
