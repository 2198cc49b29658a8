#pragma once
// LIRF+Verify (Appendix A.1, Alg. 2): perform, verify, and perform again if unconvinced.
//   1. run pi_T for one task episode from the world as it is;
//   2. keep the world, run pi_R in the probe view; o* is the frame afterwards;
//   3. stop if the Judge claims success (D(o*) > 0.5 by default) or after 10 iterations; else
//      keep the world and repeat from 1.
// The world is never reset in between: the task policy resumes from it as it is (lirf::resume;
// on the bundled door the task robot's hand returns to its start pose, the door and latch stay).
//
// Verifier is the runtime component for robot code: any InteractiveEnvironment, a task Policy,
// a probe Policy (learned pi_R or scripted) and a Classifier; it never reads success(). The
// evaluation helpers below do, to report the ground-truth success of the whole procedure and
// success against the iteration budget (Fig. 6).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/reward/probe.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

struct VerifyConfig {
  int max_iterations = 10;      // perform-verify cycles before giving up (Alg. 2)
  Judge judge;                  // how each verification is judged (probe.hpp)
  bool deterministic_task = true;  // pi_T performs by its mode

  void validate() const {
    judge.validate("VerifyConfig");
    require(max_iterations > 0, "VerifyConfig", "max_iterations must be positive", max_iterations);
  }
};

struct VerifyResult {
  bool claimed_success = false;  // the judge claimed success at the last verification
  int iterations = 0;            // perform-verify cycles used, 1..max_iterations
  Scalar d_star = 0;             // D(o*) of the last verification
};

// What a caller may watch after each verification (e.g. to log, or to read ground truth).
struct VerifyIteration {
  int iteration = 0;  // 1-based
  Scalar d_star = 0;
  bool claimed = false;
};

struct NoVerifyCallback {
  void operator()(const VerifyIteration&) const {}
};
// Called with the 1-based iteration after each perform, before the probe touches the world.
struct NoPerformCallback {
  void operator()(int) const {}
};

template <class TaskPolicy, class ProbePolicy, class C>
class Verifier {
 public:
  Verifier(TaskPolicy& pi_t, ProbePolicy& pi_r, const C& d, VerifyConfig cfg = {})
      : pi_t_(pi_t), pi_r_(pi_r), d_(d), cfg_((cfg.validate(), cfg)) {}

  // Runs Alg. 2 on the world as it is now (the caller sets it up, e.g. env.reset(rng)).
  template <InteractiveEnvironment Env, class OnIteration = NoVerifyCallback, class OnPerform = NoPerformCallback>
    requires PolicyFor<TaskPolicy, Env> && PolicyFor<ProbePolicy, ProbeOf<Env>> && Classifier<C, FrameOf<Env>>
  VerifyResult run(Env& env, Rng& rng, OnIteration&& on_iteration = {}, OnPerform&& on_perform = {}) {
    VerifyResult r;
    for (int i = 1; i <= cfg_.max_iterations; ++i) {
      perform(env, rng);
      on_perform(i);
      r.d_star = probe_verdict(env, pi_r_, d_, rng, cfg_.judge);
      r.iterations = i;
      r.claimed_success = cfg_.judge.claims_success(r.d_star);
      on_iteration(VerifyIteration{i, r.d_star, r.claimed_success});
      if (r.claimed_success) break;
    }
    return r;
  }

  // One task episode from the world as it is (lirf::resume), without reset.
  template <InteractiveEnvironment Env>
    requires PolicyFor<TaskPolicy, Env>
  void perform(Env& env, Rng& rng) {
    // The probe had the world; the task robot takes it back as it is (history and clock restart).
    RolloutOptions opt;
    opt.start = EpisodeStart::resume;
    opt.deterministic = cfg_.deterministic_task;
    rollout(env, pi_t_, rng, opt);
  }

  const VerifyConfig& config() const { return cfg_; }

 private:
  TaskPolicy& pi_t_;
  ProbePolicy& pi_r_;
  const C& d_;
  VerifyConfig cfg_;
};

// Alg. 2 once, as a function.
template <InteractiveEnvironment Env, class TaskPolicy, class ProbePolicy, class C,
          class OnIteration = NoVerifyCallback>
  requires PolicyFor<TaskPolicy, Env> && PolicyFor<ProbePolicy, ProbeOf<Env>> && Classifier<C, FrameOf<Env>>
VerifyResult perform_and_verify(Env& env, TaskPolicy& pi_t, ProbePolicy& pi_r, const C& d, Rng& rng,
                                const VerifyConfig& cfg = {}, OnIteration&& on_iteration = {}) {
  return Verifier<TaskPolicy, ProbePolicy, C>(pi_t, pi_r, d, cfg).run(env, rng,
                                                                     std::forward<OnIteration>(on_iteration));
}

// ---- Evaluation (ground truth) ----------------------------------------------------------------

struct VerifyEvaluation {
  int episodes = 0;
  double success_rate = 0;     // ground truth at the end of LIRF+Verify (Table 1)
  double claimed_rate = 0;     // episodes that stopped with a claim of success
  double false_claim_rate = 0; // claimed success, ground truth failure
  double mean_iterations = 0;
  // What the probe itself did to the task, by ground truth read just before and just after each
  // verification: episodes in which some verification turned a failure into a success (the
  // probe finished the task robot's work), and in which one turned a success into a failure
  // (the probe undid it).
  double probe_completed_rate = 0;
  double probe_undid_rate = 0;
  // success_by_budget[k - 1]: ground-truth success rate had the budget been k iterations (Fig. 6);
  // k = 1 is plain "perform, then verify once".
  std::vector<double> success_by_budget;
  std::vector<int> iterations_histogram;  // [k - 1]: episodes that used exactly k iterations
};

// Resets the world for each episode, runs Alg. 2, and reads success() after every perform and
// after every verification.
// One pass gives every budget: a run with budget k ends where this run stood after iteration
// min(k, stop).
template <InteractiveEnvironment Env, class TaskPolicy, class ProbePolicy, class C>
  requires PolicyFor<TaskPolicy, Env> && PolicyFor<ProbePolicy, ProbeOf<Env>> && Classifier<C, FrameOf<Env>>
VerifyEvaluation evaluate_verify(Env& env, TaskPolicy& pi_t, ProbePolicy& pi_r, const C& d, int episodes, Rng& rng,
                                 const VerifyConfig& cfg = {}) {
  require(episodes > 0, "evaluate_verify", "episodes must be positive", episodes);
  Verifier<TaskPolicy, ProbePolicy, C> verifier(pi_t, pi_r, d, cfg);
  const int k_max = cfg.max_iterations;
  VerifyEvaluation ev;
  ev.episodes = episodes;
  ev.success_by_budget.assign(static_cast<std::size_t>(k_max), 0.0);
  ev.iterations_histogram.assign(static_cast<std::size_t>(k_max), 0);
  std::vector<bool> gt(static_cast<std::size_t>(k_max));
  for (int e = 0; e < episodes; ++e) {
    env.reset(rng);
    bool success_before_verify = false, completed = false, undid = false;
    const VerifyResult r = verifier.run(
        env, rng,
        [&](const VerifyIteration& it) {
          const bool now = env.success();
          completed = completed || (!success_before_verify && now);
          undid = undid || (success_before_verify && !now);
          gt[static_cast<std::size_t>(it.iteration - 1)] = now;
        },
        [&](int) { success_before_verify = env.success(); });
    ev.probe_completed_rate += completed;
    ev.probe_undid_rate += undid;
    const bool ok = gt[static_cast<std::size_t>(r.iterations - 1)];
    for (int k = 1; k <= k_max; ++k)
      ev.success_by_budget[static_cast<std::size_t>(k - 1)] += gt[static_cast<std::size_t>(std::min(k, r.iterations) - 1)];
    ev.success_rate += ok;
    ev.claimed_rate += r.claimed_success;
    ev.false_claim_rate += r.claimed_success && !ok;
    ev.mean_iterations += r.iterations;
    ++ev.iterations_histogram[static_cast<std::size_t>(r.iterations - 1)];
  }
  for (double& s : ev.success_by_budget) s /= episodes;
  ev.success_rate /= episodes;
  ev.claimed_rate /= episodes;
  ev.false_claim_rate /= episodes;
  ev.mean_iterations /= episodes;
  ev.probe_completed_rate /= episodes;
  ev.probe_undid_rate /= episodes;
  return ev;
}

}  // namespace lirf
