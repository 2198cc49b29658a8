// Must not compile: the world has no step(), so it is not a lirf::Environment, and History must
// say so where it is named instead of failing inside its own step().
// Built with LIRF_COMPILE_FAIL_FIXED (the member supplied) it must compile.
#include "lirf/core/history.hpp"

namespace {

struct World {
  using Observation = lirf::Vec<2>;
  using Action = lirf::Vec<1>;
  static constexpr int horizon = 5;
  Observation reset(lirf::Rng&) { return Observation::Zero(); }
  Observation observe() const { return Observation::Zero(); }
#ifdef LIRF_COMPILE_FAIL_FIXED
  lirf::Step<Observation> step(const Action&) { return {Observation::Zero(), 0, false}; }
#endif
};

}  // namespace

int main() {
  lirf::Rng rng(1);
  lirf::History<World, 2> env;
  env.reset(rng);
  return env.step(World::Action::Zero()).terminal ? 1 : 0;
}
