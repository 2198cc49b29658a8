// valve_screwing: the paper's D'Claw screwing experiment on the bundled motor-locked valve.
// A tight valve looks exactly like an untouched one; the probe learns to try to unscrew it. The
// world and its settings are ValveScrewingTask (lirf/experiment/bullet/valve.hpp), the protocol
// run_experiment (lirf/experiment/protocol.hpp). `valve_screwing --help` lists the options.
#include "lirf/experiment/bullet/valve.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
  return lirf::experiment_main<lirf::ValveScrewingTask>(argc, argv, "LIRF on the motor-locked D'Claw screw valve",
                                                        lirf_examples_commit());
}
