#pragma once
// WeightedBlocks (the paper's weighted block stacking task) with its scripted expert and
// scripted probe: the one include for the blocks. Each part has its own header in blocks/:
// state.hpp (the physical instance and its flat codec), world.hpp (the world and its probe
// view), expert.hpp, scripted_probe.hpp.
#include "lirf/envs/bullet/blocks/expert.hpp"
#include "lirf/envs/bullet/blocks/scripted_probe.hpp"
#include "lirf/envs/bullet/blocks/state.hpp"
#include "lirf/envs/bullet/blocks/world.hpp"
