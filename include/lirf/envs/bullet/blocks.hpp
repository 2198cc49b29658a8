#pragma once
#include "lirf/envs/bullet/blocks/world.hpp"
