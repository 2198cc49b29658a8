#pragma once
// The "GT State Reward" baseline (Sec. 5, Appendix A.4.3): the task policy, with the same
// observations as LIRF, trained on a sparse reward given at success.
//
// GROUND TRUTH. This is the only learning code in lirf that calls success(): it is the oracle
// the other methods are measured against, not a method a user of LIRF would have.
#include "lirf/core/concepts.hpp"

namespace lirf {

struct GroundTruthReward {
  enum class When {
    every_step,  // 1 after every step that ends in success: reach it and stay there
    last_step,   // 1 only if the episode ends in success
  };
  When when = When::every_step;

  template <ActionableEnvironment Env>
  Scalar reward(Env& env, const Step<typename Env::Observation>&, int, bool last) const {
    if (when == When::last_step && !last) return 0;
    return env.success() ? Scalar(1) : Scalar(0);  // ground truth, see above
  }
};

}  // namespace lirf
