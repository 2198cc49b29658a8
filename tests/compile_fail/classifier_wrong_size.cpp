// Must not compile: the classifier judges four numbers, MiniDoor's frames have three. Eigen
// would convert between the sizes, so only lirf::Classifier's comparison of the named
// Observation types stops it at the call, before an assertion deep inside irf.hpp.
// Built with LIRF_COMPILE_FAIL_FIXED (the right frame size) it must compile.
#include <vector>

#include "lirf/reward/irf.hpp"
#include "lirf/testing.hpp"

namespace {

#ifdef LIRF_COMPILE_FAIL_FIXED
constexpr int frame_dim = 3;
#else
constexpr int frame_dim = 4;
#endif

struct Shut {
  using Observation = lirf::Vec<frame_dim>;
  lirf::Scalar logit(const Observation& o) const { return 10 * (lirf::Scalar(0.1) - o[0]); }
  lirf::Scalar probability(const Observation& o) const { return lirf::sigmoid(logit(o)); }
};

}  // namespace

int main() {
  lirf::Rng rng(1);
  lirf::testing::MiniDoor world;
  const std::vector<lirf::testing::MiniDoor::State> examples{world.sample_success(rng)};
  return lirf::evaluate_single_frame(world, Shut{}, examples).accuracy >= 0 ? 0 : 1;
}
