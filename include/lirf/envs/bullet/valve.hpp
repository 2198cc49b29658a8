#pragma once
// ScrewValve (the paper's D'Claw screw tightening task, motor-locked) with its turning gait,
// scripted expert and scripted probe: the one include for the valve. Each part has its own
// header in valve/: state.hpp (the physical instance and its flat codec), world.hpp (the world
// and its probe view), gait.hpp, expert.hpp, scripted_probe.hpp.
#include "lirf/envs/bullet/valve/expert.hpp"
#include "lirf/envs/bullet/valve/gait.hpp"
#include "lirf/envs/bullet/valve/scripted_probe.hpp"
#include "lirf/envs/bullet/valve/state.hpp"
#include "lirf/envs/bullet/valve/world.hpp"
