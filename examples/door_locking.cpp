// door_locking: the paper's main experiment on the bundled Bullet door, end to end.
//   1. VICE: a single-frame classifier D and a first task policy pi_T^0 from 110 locked doors
//   2. negatives: the final states of pi_T^0's rollouts
//   3. IRF: a probe policy pi_R that pulls the door so that D* tells locked from not
//   4. LIRF: the task policy, from scratch, against D(o_t) + lambda D* at the last step, while
//      a copy of pi_R keeps learning on its outcomes (irf_refresh.hpp)
// then evaluates VICE, LIRF and LIRF+Verify over 100 episodes, the IRF's accuracy, and the
// baselines asked for (--gt, --gaifo, --manual-irf, --ablate-lambda). The world and its settings
// are DoorLockingTask (lirf/experiment/bullet/door.hpp); the protocol is run_experiment
// (lirf/experiment/protocol.hpp). `door_locking --help` lists the options.
#include "lirf/experiment/bullet/door.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
  return lirf::experiment_main<lirf::DoorLockingTask>(argc, argv,
                                                         "LIRF on the bundled Bullet door (the main job)", lirf_examples_commit());
}
