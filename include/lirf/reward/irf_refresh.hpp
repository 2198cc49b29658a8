#pragma once
// An option for stage 4: pi_R keeps learning while pi_T trains against it (off by default).
//
// Alg. 1 trains pi_R once, on N from pi_T^0, and then holds it fixed. The paper calls pi_R a
// "GAN-like adversarial critic" (Sec. 3.2), and a critic that stops learning can be exploited:
// pi_T drifts to outcomes s_T unlike anything in N, where pi_R's behaviour was never trained and
// D(o*) may read success. (On the bundled door: a door flung against its stop, which the probe
// then shuts, and a shut door looks locked.) IrfRefresh closes the loop the way VICE does for D:
//   - after every task episode, s_T (the state before the probe moves it) joins a ring of the
//     `recent` latest outcomes;
//   - every `every` task episodes, pi_R trains `steps` more probe steps in the IRF POMDP on P
//     against N and the recent outcomes, paid Eq. 1 with the same fixed D.
//
// The outcomes are labelled negative without ground truth, as VICE labels every policy frame.
// Once pi_T succeeds, some of them are true successes like those in P; for those Eq. 1 is
// maximised by D(o*) near the P : N odds, and destroying the success (log(1 - D) on N, but log D
// -> -inf on P) stays the costly answer, so the learned test ("pull, and a locked door holds")
// is kept. The refresh episodes are counted in IrfRefreshStats, not reported through the
// training callbacks.
#include <optional>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/reward/irf.hpp"
#include "lirf/reward/task_reward.hpp"
#include "lirf/rl/loop.hpp"

namespace lirf {

struct IrfRefreshConfig {
  int every = 0;     // task episodes between refreshes; 0 keeps pi_R fixed (Alg. 1 as printed)
  long steps = 100;  // probe steps per refresh (a multiple of the probe horizon: whole episodes)
  int recent = 200;  // latest task outcomes s_T kept as extra negatives
  // The refreshed pi_R is a trained copy with an empty replay. With warm_up (the default), it
  // first repeats SAC's uniform-random warm-up (the probe config's learning_starts) in its
  // refresh episodes and then learns from those steps too, which costs it accuracy for a while.
  // Off, it acts and learns as the trained pi_R from its first step: a steadier critic, which
  // is not the default because pi_T learned less against it on the bundled door
  // (docs/results/door_locking.md, section "IRF refresh").
  bool warm_up = true;
  // Whether the outcomes of Verify-aware re-performs (TaskRewardConfig::retries) join the recent
  // outcomes too. Off, pi_R keeps learning on what pi_T does from a fresh start, as N came from
  // pi_T^0's fresh starts, and `every` counts fresh starts only; the re-performs' outcomes are
  // still paid Eq. 2.
  bool reperformed_outcomes = true;

  bool enabled() const { return every > 0; }
  void validate() const {
    require(every >= 0, "IrfRefreshConfig", "every must be >= 0", every);
    require(steps > 0, "IrfRefreshConfig", "steps must be positive", steps);
    require(recent > 0, "IrfRefreshConfig", "recent must be positive", recent);
  }

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<IrfRefreshConfig>() == 5, "IrfRefreshConfig has another field: add it to visit_fields");
    v("every", every);
    v("steps", steps);
    v("recent", recent);
    v("warm_up", warm_up);
    v("reperformed_outcomes", reperformed_outcomes);
  }
};

struct IrfRefreshStats {
  long refreshes = 0;       // refresh rounds run
  long probe_episodes = 0;  // IRF episodes in them
  long outcomes = 0;        // task outcomes s_T seen (the ring keeps the latest `recent`)
};

template <InteractiveEnvironment World, class ProbeAgent, class C>
  requires Agent<ProbeAgent, IrfPomdp<World>> && Classifier<C, FrameOf<World>>
class IrfRefresh {
 public:
  using State = typename World::State;

  IrfRefresh(ProbeAgent& pi_r, const C& d, std::vector<State> positives, std::vector<State> negatives,
             const IrfRefreshConfig& cfg, Rng rng)
      : pi_r_(pi_r), d_(d), cfg_((cfg.validate(), cfg)), p_(std::move(positives)), n_(std::move(negatives)),
        rng_(std::move(rng)) {
    require(!p_.empty(), "IrfRefresh", "need at least one positive example", p_.size());
    require(!n_.empty(), "IrfRefresh", "need at least one negative example", n_.size());
    recent_.reserve(static_cast<std::size_t>(cfg_.recent));
  }

  // One finished task episode: `s_T` is its outcome. Refreshes pi_R (moving `world`) when due.
  void after_episode(World& world, const State& s_T) {
    if (recent_.size() < static_cast<std::size_t>(cfg_.recent)) recent_.push_back(s_T);
    else recent_[static_cast<std::size_t>(stats_.outcomes % cfg_.recent)] = s_T;
    ++stats_.outcomes;
    if (cfg_.enabled() && stats_.outcomes % cfg_.every == 0) refresh(world);
  }

  // One refresh round: `steps` probe steps of Eq. 1 on P against N and the recent outcomes.
  void refresh(World& world) {
    std::vector<State> negatives = n_;  // the IRF POMDP owns its examples
    negatives.insert(negatives.end(), recent_.begin(), recent_.end());
    IrfPomdp<World> irf(world, p_, std::move(negatives));
    IrfReward<C> reward(d_);
    train(irf, pi_r_, reward, cfg_.steps, rng_);
    ++stats_.refreshes;
    stats_.probe_episodes += irf.report().episodes;
  }

  const IrfRefreshStats& stats() const { return stats_; }
  const IrfRefreshConfig& config() const { return cfg_; }
  const std::vector<State>& recent_outcomes() const { return recent_; }  // ring order, not age order

 private:
  ProbeAgent& pi_r_;
  const C& d_;
  IrfRefreshConfig cfg_;
  std::vector<State> p_, n_, recent_;
  Rng rng_;
  IrfRefreshStats stats_;
};

// Eq. 2 paid by a pi_R that IrfRefresh keeps training: a RewardSource for stage 4.
template <InteractiveEnvironment World, class ProbeAgent, class C>
class RefreshedTaskReward {
 public:
  RefreshedTaskReward(const C& d, ProbeAgent& pi_r, const TaskRewardConfig& cfg,
                      IrfRefresh<World, ProbeAgent, C> refresh, Rng rng)
      : eq2_(d, pi_r, cfg, std::move(rng)), refresh_(std::move(refresh)) {}

  Scalar reward(World& env, const Step<typename World::Observation>& s, int t, bool last) {
    if (!last) return eq2_.reward(env, s, t, last);
    const State s_T = env.state();  // before the probe moves the world
    const Scalar r = eq2_.reward(env, s, t, last);
    // A re-perform starts from the world as the probe left it, which a refresh round moves;
    // otherwise the loop resets the world next.
    std::optional<State> after_probe;
    if (eq2_.retry_due()) after_probe = env.state();
    const long rounds = refresh_.stats().refreshes;
    if (refresh_.config().reperformed_outcomes || !eq2_.reperforming()) refresh_.after_episode(env, s_T);
    if (after_probe && refresh_.stats().refreshes != rounds) env.restore(*after_probe);
    return r;
  }

  template <class Env>
  bool resume_next(Env& env) { return eq2_.resume_next(env); }

  const TaskRewardStats& stats() const { return eq2_.stats(); }
  const IrfRefresh<World, ProbeAgent, C>& refresh() const { return refresh_; }

 private:
  using State = typename World::State;
  TaskReward<C, ProbeAgent> eq2_;
  IrfRefresh<World, ProbeAgent, C> refresh_;
};

struct RefreshedTaskRewardStats {
  TaskRewardStats task_reward;
  IrfRefreshStats refresh;
};

// Stage 4 with a learning critic, as one call: trains `agent` (pi_T) for `steps` environment
// steps against Eq. 2 while `pi_r` keeps training on P, N and pi_T's outcomes.
template <InteractiveEnvironment Env, Agent<Env> A, class C, class ProbeAgent, class OnEpisode = NoCallback>
  requires Classifier<C, FrameOf<Env>> && Agent<ProbeAgent, IrfPomdp<Env>>
RefreshedTaskRewardStats train_lirf_refreshed(Env& env, A& agent, const C& d, ProbeAgent& pi_r,
                                        std::vector<typename Env::State> positives,
                                        std::vector<typename Env::State> negatives, const TaskRewardConfig& task_reward,
                                        const IrfRefreshConfig& refresh, long steps, Rng& rng,
                                        OnEpisode&& on_episode = {}) {
  IrfRefresh<Env, ProbeAgent, C> critic(pi_r, d, std::move(positives), std::move(negatives), refresh, rng.split());
  RefreshedTaskReward<Env, ProbeAgent, C> reward(d, pi_r, task_reward, std::move(critic), rng.split());
  train(env, agent, reward, steps, rng, std::forward<OnEpisode>(on_episode));
  return {reward.stats(), reward.refresh().stats()};
}

}  // namespace lirf
