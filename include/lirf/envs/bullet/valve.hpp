#pragma once
#include "lirf/envs/bullet/valve/world.hpp"
