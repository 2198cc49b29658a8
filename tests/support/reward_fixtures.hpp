#pragma once
// What the unit tests of the LIRF stages share (tests/test_<header>.cpp): the toy MiniDoor
// world seen through four frames, tiny networks and agents, scripted classifiers and policies.
// Small networks and few steps, so the tests also run under Debug + sanitizers; the learning
// results are in test_reward_learning.cpp.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <string>
#include <tuple>
#include <vector>

#include "lirf/lirf.hpp"
#include "lirf/testing.hpp"
#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using lirf::Scalar;
using lirf::Vec;
using lirf::testing::deg;
using lirf::testing::MiniDoor;

namespace reward_test {

using World = lirf::History<MiniDoor, 4>;
using GuardedWorld = lirf::History<lirf::testing::SuccessGuard<MiniDoor>, 4>;
using TinyTask = lirf::Sac<12, 2, lirf::Mlp<12, 16, 16, 4>, lirf::Mlp<14, 16, 16, 1>>;
using TinyProbe = lirf::Sac<4, 1, lirf::Mlp<4, 16, 16, 2>, lirf::Mlp<5, 16, 16, 1>>;
using TinyNet = lirf::Mlp<3, 16, 16, 1>;
using TinyVice = lirf::Vice<TinyNet>;
using TinyLirf = lirf::LirfPipeline<World, TinyTask, TinyVice, TinyProbe>;
using PullProbe = lirf::testing::ConstantPolicy<Vec<1>, Vec<1>>;  // MiniDoor's probe, unwrapped

// D from the slider alone: about 0.73 when shut, low when open. Scripted, so rewards are exact.
struct SliderD {
  using Observation = Vec<3>;
  Scalar logit(const Vec<3>& o) const { return 10 * (Scalar(0.1) - o[0]); }
  Scalar probability(const Vec<3>& o) const { return lirf::sigmoid(logit(o)); }
};

// D(shut) = 0.45: the gentle pull leaves a locked door shut, so D* > 0.5 calls every success a
// failure. For the threshold and the verdict's calibration.
struct ShyD {
  using Observation = Vec<3>;
  Scalar logit(const Vec<3>& o) const { return 10 * (Scalar(0.1) - o[0]) - Scalar(1.2); }
  Scalar probability(const Vec<3>& o) const { return lirf::sigmoid(logit(o)); }
};

// Ten locked doors (P) and ten shut, unlocked ones that a pull opens (N), from `world`.
template <class W>
std::pair<std::vector<MiniDoor::State>, std::vector<MiniDoor::State>> shut_doors(W& world, lirf::Rng& rng) {
  std::vector<MiniDoor::State> p, n;
  for (int i = 0; i < 10; ++i) {
    p.push_back(world.sample_success(rng));
    n.push_back(MiniDoor::State(0, rng.uniform(80, 100) * deg));
  }
  return {p, n};
}

inline PullProbe pull(Scalar a) {
  PullProbe p;
  p.action = Vec<1>(a);
  return p;
}

inline lirf::SacConfig tiny_sac() {
  lirf::SacConfig c;
  c.batch_size = 32;
  c.buffer_size = 4000;
  c.learning_starts = 50;
  c.actor_lr = c.critic_lr = c.alpha_lr = 1e-3;
  return c;
}

inline lirf::LirfPipelineConfig tiny_pipeline(std::uint64_t seed = 7) {
  lirf::LirfPipelineConfig c;
  c.seed = seed;
  c.positives = 12;
  c.negatives = 6;
  c.vice_steps = 240;
  c.irf_steps = 120;
  c.lirf_steps = 240;
  c.task = c.probe = tiny_sac();
  c.vice.classifier.batch_size = 32;
  c.vice.train_every = 4;
  return c;
}


// Every parameter vector and optimiser state, for bitwise comparisons.
template <class L>
std::vector<lirf::Vector> learned_numbers(L& l) {
  std::vector<lirf::Vector> out;
  l.visit_state([&](const char*, lirf::ParamsRef p) { out.push_back(p); });
  l.visit_optimisers([&](const char*, lirf::Adam& a) {
    out.push_back(a.first_moment());
    out.push_back(a.second_moment());
    out.push_back(lirf::Vector::Constant(1, static_cast<Scalar>(a.steps())));
  });
  return out;
}

// A State with its own serialisation, and one served by a StateCodec specialisation.
struct Blob {
  double a = 0;
  float b = 0;
  Eigen::VectorXd to_vector() const { return Eigen::Vector2d(a, b); }
  static Blob from_vector(const Eigen::VectorXd& v) { return {v[0], static_cast<float>(v[1])}; }
};
struct Pair {
  int i = 0;
  double x = 0;
};

// MiniDoor that counts reset() calls: a re-perform starts without one.
struct CountingDoor : MiniDoor {
  int resets = 0;
  Observation reset(lirf::Rng& rng) {
    ++resets;
    return MiniDoor::reset(rng);
  }
};
static_assert(lirf::InteractiveEnvironment<CountingDoor>);

// A scripted learner for the training loop: pushes the door shut and turns the latch by `turn`
// x 30 degrees on the first step of each episode; records each episode's first observation.
struct ScriptedLearner {
  using Observation = Vec<3>;
  using Action = Vec<2>;
  Scalar turn = -1;
  int t = 0;
  std::vector<Vec<3>> starts;
  void begin_episode() { t = 0; }
  Action act(const Observation&, lirf::Rng&, bool) const { return Action(1, 0); }
  Action collect_action(const Observation& o, lirf::Rng&) {
    if (t == 0) starts.push_back(o);
    return Action(1, t++ == 0 ? turn : Scalar(0));
  }
  void observe(const Observation&, const Action&, Scalar, const Observation&, bool) {}
  void train_step(lirf::Rng&) {}
};
static_assert(lirf::Agent<ScriptedLearner, CountingDoor>);

// Pushes the door shut and turns the latch 30 degrees on the first step of each episode.
struct TurnOncePolicy {
  using Observation = Vec<3>;
  using Action = Vec<2>;
  int t = 0, episodes = 0;
  void begin_episode() {
    t = 0;
    ++episodes;
  }
  Action act(const Observation&, lirf::Rng&, bool) { return Action(1.0f, t++ == 0 ? -1.0f : 0.0f); }
};
}  // namespace reward_test

template <>
struct lirf::StateCodec<reward_test::Pair> {
  static Eigen::VectorXd to_vector(const reward_test::Pair& p) { return Eigen::Vector2d(p.i, p.x); }
  static reward_test::Pair from_vector(const Eigen::VectorXd& v) { return {static_cast<int>(v[0]), v[1]}; }
};
