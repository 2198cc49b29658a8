// VICE, negatives, IRF and LIRF never read ground truth on the blocks (experiment_guard.hpp).
#include "experiment_guard.hpp"
#include "lirf/experiment/bullet/blocks.hpp"

TEST_CASE("block stacking's stages read no ground truth") {
  using W = lirf::TimeFeature<lirf::testing::SuccessGuard<lirf::envs::WeightedBlocks>, lirf::ProbeClock::none>;
  static_assert(std::same_as<lirf::FrameOf<W>, lirf::FrameOf<lirf::BlockStackingTask::Pipeline::World>>);
  guard_test::check_stages_read_no_ground_truth<lirf::BlockStackingTask, W>([](W& w) -> auto& { return w.base(); });
}
