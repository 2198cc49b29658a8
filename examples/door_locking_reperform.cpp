// door_locking_reperform: the main job with Verify-aware training where the task policy sees that
// it is re-performing (DoorLockingReperformTask, lirf/experiment/bullet/door.hpp): a lever for
// the door's seeds whose pi_T stops a quarter turn short (docs/results/door_locking.md).
// `door_locking_reperform --help` lists the options; they are door_locking's.
#include "lirf/experiment/bullet/door.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
  return lirf::experiment_main<lirf::DoorLockingReperformTask>(
      argc, argv, "LIRF on the bundled Bullet door, trained with re-performs it can see", lirf_examples_commit());
}
