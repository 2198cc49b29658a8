#pragma once
// lirf/core.hpp: the core only (worlds' contracts, wrappers, networks, SAC and its loop; no
// reward stages, no Bullet). lirf/lirf.hpp is the whole library but the Bullet worlds.
#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/deep_sets.hpp"
#include "lirf/nn/init.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/nn/network.hpp"
#include "lirf/rl/evaluate.hpp"
#include "lirf/rl/loop.hpp"
#include "lirf/rl/replay_buffer.hpp"
#include "lirf/rl/sac.hpp"
#include "lirf/rl/squashed_gaussian.hpp"
