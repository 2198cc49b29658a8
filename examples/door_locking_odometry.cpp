// door_locking_odometry: the main job where the task policy also sees how far it has turned the
// knob since the episode began (DoorLockingOdometryTask, lirf/experiment/bullet/door.hpp): a
// lever for the door's seeds whose pi_T stops a quarter turn short (docs/results/door_locking.md).
// `door_locking_odometry --help` lists the options; they are door_locking's.
#include "lirf/experiment/bullet/door.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
  return lirf::experiment_main<lirf::DoorLockingOdometryTask>(
      argc, argv, "LIRF on the bundled Bullet door, the task policy counting its knob turns", lirf_examples_commit());
}
