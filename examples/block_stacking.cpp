// block_stacking: the paper's weighted block stacking experiment on the bundled Bullet blocks.
// Three blocks look alike; one is heavy, and only a tower with it at the bottom stands a poke.
// The world, the Deep Sets networks and the settings are BlockStackingTask
// (lirf/experiment/bullet/blocks.hpp), the protocol run_experiment (lirf/experiment/protocol.hpp).
// `block_stacking --help` lists the options. Built with LIRF_BLOCKS_VARIANT = 1 or 2 it is
// block_stacking_weighed (D sees the hefted weights) or block_stacking_weighed_hefted (and the
// positives show the weights the robot would have hefted): docs/results/block_stacking.md
// compares the three.
#include "lirf/experiment/bullet/blocks.hpp"
#include "lirf/experiment/program.hpp"

#include "build_info.hpp"

int main(int argc, char** argv) {
#if LIRF_BLOCKS_VARIANT == 1
  using Task = lirf::BlockStackingWeighedTask;
#elif LIRF_BLOCKS_VARIANT == 2
  using Task = lirf::BlockStackingWeighedHeftedTask;
#else
  using Task = lirf::BlockStackingTask;
#endif
  return lirf::experiment_main<Task>(argc, argv, "LIRF on the weighted blocks", lirf_examples_commit());
}
