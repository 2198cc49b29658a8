#pragma once
// Every LIRF stage, baseline and helper (no Bullet).
#include "lirf/reward/checkpointing.hpp"
#include "lirf/reward/classifier.hpp"
#include "lirf/reward/gaifo.hpp"
#include "lirf/reward/gt_reward.hpp"
#include "lirf/reward/irf.hpp"
#include "lirf/reward/irf_refresh.hpp"
#include "lirf/reward/lirf.hpp"
#include "lirf/reward/negatives.hpp"
#include "lirf/reward/pipeline.hpp"
#include "lirf/reward/threshold.hpp"
#include "lirf/reward/verify.hpp"
#include "lirf/reward/vice.hpp"
