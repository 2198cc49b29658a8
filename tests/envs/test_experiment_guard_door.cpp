// VICE, negatives, IRF and LIRF never read ground truth on the door tasks (experiment_guard.hpp).
#include "experiment_guard.hpp"
#include "lirf/experiment/bullet/door.hpp"

namespace {
template <class Door>
using Guarded = lirf::TimeFeature<lirf::History<lirf::testing::SuccessGuard<Door>, 2>, lirf::ProbeClock::none>;
}

TEST_CASE("door locking's stages read no ground truth, the knob count included") {
  // The count is summed from the knob's frames, never from the latch (angle_odometry.hpp).
  using W = lirf::TimeFeature<lirf::History<lirf::AngleOdometry<lirf::testing::SuccessGuard<lirf::envs::DoorLock>, 15, 4>, 2>,
                              lirf::ProbeClock::none>;
  static_assert(std::same_as<W::Observation, lirf::DoorLockingTask::Pipeline::World::Observation>);
  guard_test::check_stages_read_no_ground_truth<lirf::DoorLockingTask, W>(
      [](W& w) -> auto& { return w.base().base().base(); });
}

TEST_CASE("door closing's stages read no ground truth") {
  using W = Guarded<lirf::envs::DoorClose>;
  guard_test::check_stages_read_no_ground_truth<lirf::DoorClosingTask, W>([](W& w) -> auto& { return w.base().base(); });
}
