// VICE, negatives, IRF and LIRF never read ground truth on the valve (experiment_guard.hpp).
#include "experiment_guard.hpp"
#include "lirf/experiment/bullet/valve.hpp"

TEST_CASE("valve screwing's stages read no ground truth") {
  using W = lirf::TimeFeature<lirf::History<lirf::testing::SuccessGuard<lirf::envs::ScrewValve>,
                                            lirf::ValveScrewingTask::frames>,
                              lirf::ProbeClock::none>;
  static_assert(std::same_as<lirf::FrameOf<W>, lirf::FrameOf<lirf::ValveScrewingTask::Pipeline::World>>);
  guard_test::check_stages_read_no_ground_truth<lirf::ValveScrewingTask, W>(
      [](W& w) -> auto& { return w.base().base(); });
}
