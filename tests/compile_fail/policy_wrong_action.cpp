// Must not compile: the policy acts in two dimensions, the pendulum takes one torque. Eigen
// would convert between the sizes, so only lirf::Policy's comparison of the named Action
// types stops it at the call, before an assertion deep inside the evaluation loop.
// Built with LIRF_COMPILE_FAIL_FIXED (the right action size) it must compile.
#include "lirf/envs/pendulum.hpp"
#include "lirf/rl/evaluate.hpp"

namespace {

#ifdef LIRF_COMPILE_FAIL_FIXED
constexpr int action_dim = 1;
#else
constexpr int action_dim = 2;
#endif

struct Still {
  using Observation = lirf::Vec<3>;
  using Action = lirf::Vec<action_dim>;
  Action act(const Observation&, lirf::Rng&, bool) { return Action::Zero(); }
};

}  // namespace

int main() {
  lirf::Rng rng(1);
  lirf::Pendulum env;
  Still policy;
  return lirf::evaluate(env, policy, 1, rng).returns.size() == 1 ? 0 : 1;
}
