// door_closing: the appendix's fully observed control task on the bundled door. Success (a
// closed door) is visible in a single frame, so VICE alone should solve it and LIRF should keep
// it. The world and its settings are DoorClosingTask (lirf/experiment/bullet/door.hpp).
#include "lirf/experiment/bullet/door.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
  return lirf::experiment_main<lirf::DoorClosingTask>(argc, argv,
                                                         "VICE and LIRF on the fully observed door closing", lirf_examples_commit());
}
