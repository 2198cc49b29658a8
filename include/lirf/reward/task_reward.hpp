#pragma once
// Stage 4 of LIRF (Alg. 1 line 4, Eq. 2): the task reward with the interactive terminal term
//   R(o_t) = D(o_t)                 for t < T
//   R(o_T) = D(o_T) + lambda D(o*)  at the last step,
// where o* is the frame after running pi_R in the probe view from s_T, judged by
// TaskRewardConfig::judge (probe.hpp: D(o*) of pi_R's mode by default; IrfVerdict::least pays
// the least D over the probe's frames instead). In the paper's words this is the task reward
// with the interactive reward function's terminal term; lirf calls it TaskReward.
// lambda = 1000 as in the paper: the terminal term must outweigh the T dense D(o_t) terms,
// which a single-frame D would otherwise let the policy collect on aliased failures (Table 5).
//
// The probe policy is a template parameter: a trained SAC pi_R, or any scripted Policy in the
// probe view (the Manual IRF baseline). At the last step the world is left as the probe left
// it; the training loop resets it next.
//
// Verify-aware training (TaskRewardConfig::retries, off by default). LIRF+Verify re-performs pi_T
// from the world as the probe left it whenever its Judge claims no success: on the door, one the
// probe pulled open with the latch wherever the failed attempt left it. Alg. 1 trains pi_T only
// from reset(), so those states are new to it. With retries = k, an episode the judge does not
// claim as a success is followed by one that starts from the world as it is (the loop's
// resume_next, then lirf::resume), at most k in a row, as Verify would run it; it is paid Eq. 2
// like any other. No ground truth is read: the decision is the verdict itself. It is off by
// default because it did not help on the bundled door (docs/results/door_locking.md, section
// "Verify-aware training").
//
// From scratch or fine-tuned: the reward does not care which agent it pays. The pipeline
// (pipeline.hpp) either starts pi_T fresh or copies pi_T^0's networks, optimisers and
// temperature into it (LirfStart), with an empty replay buffer since pi_T^0's stored rewards
// were VICE's, not Eq. 2's.
#include <cmath>
#include <utility>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/reward/probe.hpp"
#include "lirf/rl/loop.hpp"

namespace lirf {

struct TaskRewardConfig {
  double lambda = 1000;  // weight of the interactive term (paper, Appendix A.5)
  // D* of the terminal term: the verdict and pi_R's mode; its threshold is the one a
  // Verify-aware re-perform follows (D* not above it), as Verify's own.
  Judge judge;
  int retries = 0;       // Verify-aware training: re-performs in a row (0: Alg. 1)
  double dense = 1;      // weight of the dense term D(o_t) (1: Eq. 2; 0: the terminal term alone)

  void validate() const {
    require(std::isfinite(lambda) && lambda >= 0, "TaskRewardConfig", "lambda must be finite and >= 0", lambda);
    judge.validate("TaskRewardConfig");
    require(retries >= 0, "TaskRewardConfig", "retries must be >= 0", retries);
    require(std::isfinite(dense) && dense >= 0, "TaskRewardConfig", "dense must be finite and >= 0", dense);
  }

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<TaskRewardConfig>() == 4, "TaskRewardConfig has another field: add it to visit_fields");
    v("lambda", lambda);
    v("judge", judge);
    v("retries", retries);
    v("dense", dense);
  }
};

struct TaskRewardStats {
  long episodes = 0;            // terminal terms paid
  double last_d_star = 0;       // D(o*) of the last episode
  double mean_d_star = 0;       // running mean of D(o*)
  long retried = 0;             // episodes started from the world as it was (Verify-aware training)
};

template <class C, class ProbePolicy>
class TaskReward {
 public:
  // `rng` drives the probe (its reset and, if not deterministic, its actions); it is copied.
  TaskReward(const C& d, ProbePolicy& pi_r, const TaskRewardConfig& cfg, Rng rng)
      : d_(d), pi_r_(pi_r), cfg_((cfg.validate(), cfg)), rng_(std::move(rng)) {}

  template <InteractiveEnvironment Env>
    requires Classifier<C, FrameOf<Env>> && PolicyFor<ProbePolicy, ProbeOf<Env>>
  Scalar reward(Env& env, const Step<typename Env::Observation>&, int, bool last) {
    Scalar r = static_cast<Scalar>(cfg_.dense) * d_.probability(frame(env));
    if (last) {
      const Scalar d_star = probe_verdict(env, pi_r_, d_, rng_, cfg_.judge);
      r += static_cast<Scalar>(cfg_.lambda) * d_star;
      ++stats_.episodes;
      stats_.last_d_star = d_star;
      stats_.mean_d_star += (d_star - stats_.mean_d_star) / double(stats_.episodes);
      retry_ = !cfg_.judge.claims_success(d_star) && streak_ < cfg_.retries;
    }
    return r;
  }

  // Whether the episode just paid is followed by a re-perform from the world as it is.
  bool retry_due() const { return retry_; }
  // Whether the episode being paid began as a re-perform (resume_next said so).
  bool reperforming() const { return streak_ > 0; }

  // The loop asks this before every episode (the first included).
  template <class Env>
  bool resume_next(Env&) {
    const bool again = retry_;
    retry_ = false;
    streak_ = again ? streak_ + 1 : 0;
    stats_.retried += again;
    return again;
  }

  const TaskRewardStats& stats() const { return stats_; }
  const TaskRewardConfig& config() const { return cfg_; }

 private:
  const C& d_;
  ProbePolicy& pi_r_;
  TaskRewardConfig cfg_;
  Rng rng_;
  TaskRewardStats stats_;
  bool retry_ = false;  // the last verdict asks for a re-perform
  int streak_ = 0;      // re-performs in a row so far
};

// Stage 4 as one call: trains `agent` (pi_T) for `steps` environment steps against Eq. 2.
template <InteractiveEnvironment Env, Agent<Env> A, class C, class ProbePolicy, class OnEpisode = NoCallback>
  requires Classifier<C, FrameOf<Env>> && PolicyFor<ProbePolicy, ProbeOf<Env>>
TaskRewardStats train_lirf(Env& env, A& agent, const C& d, ProbePolicy& pi_r, const TaskRewardConfig& cfg, long steps,
                           Rng& rng, OnEpisode&& on_episode = {}) {
  TaskReward<C, ProbePolicy> reward(d, pi_r, cfg, rng.split());
  train(env, agent, reward, steps, rng, std::forward<OnEpisode>(on_episode));
  return reward.stats();
}

}  // namespace lirf
