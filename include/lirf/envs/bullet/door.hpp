#pragma once
#include "lirf/envs/bullet/door/world.hpp"
