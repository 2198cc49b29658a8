#pragma once
// The door worlds, DoorLock and DoorClose (the paper's door-locking task and its fully observed
// control task), with their scripted expert and scripted probe: the one include for the door.
// Each part has its own header in door/: state.hpp (the physical instance and its flat codec),
// world.hpp (the worlds and their probe view), expert.hpp, scripted_probe.hpp.
#include "lirf/envs/bullet/door/expert.hpp"
#include "lirf/envs/bullet/door/scripted_probe.hpp"
#include "lirf/envs/bullet/door/state.hpp"
#include "lirf/envs/bullet/door/world.hpp"
