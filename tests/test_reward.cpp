// Unit tests of the LIRF stages on the toy MiniDoor world: classifier, Eq. 1, Eq. 2, Alg. 2,
// the baselines, checkpoints and the composed pipeline. Small networks and few steps, so the
// file also runs under Debug + sanitizers; the learning results are in test_reward_learning.cpp.
#include <doctest/doctest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "lirf/core/history.hpp"
#include "lirf/envs/pendulum.hpp"
#include "lirf/lirf.hpp"
#include "lirf/testing.hpp"
#include "support/error_text.hpp"
#include "support/allocation_counter.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using lirf::Scalar;
using lirf::Vec;
using lirf::testing::deg;
using lirf::testing::MiniDoor;

namespace {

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
  Scalar logit(const Vec<3>& o) const { return 10 * (Scalar(0.1) - o[0]); }
  Scalar probability(const Vec<3>& o) const { return lirf::sigmoid(logit(o)); }
};

PullProbe pull(Scalar a) {
  PullProbe p;
  p.action = Vec<1>(a);
  return p;
}

lirf::SacConfig tiny_sac() {
  lirf::SacConfig c;
  c.batch_size = 32;
  c.buffer_size = 4000;
  c.learning_starts = 50;
  c.actor_lr = c.critic_lr = c.alpha_lr = 1e-3;
  return c;
}

lirf::LirfPipelineConfig tiny_pipeline(std::uint64_t seed = 7) {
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
  l.visit_state([&](const char*, lirf::Vector& p) { out.push_back(p); });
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

}  // namespace

template <>
struct lirf::StateCodec<Pair> {
  static Eigen::VectorXd to_vector(const Pair& p) { return Eigen::Vector2d(p.i, p.x); }
  static Pair from_vector(const Eigen::VectorXd& v) { return {static_cast<int>(v[0]), v[1]}; }
};

// ---- compile-time contracts ------------------------------------------------------------------

template <class... T>
concept Composes = requires { typename lirf::LirfPipeline<T...>; };

static_assert(lirf::InteractiveEnvironment<MiniDoor>);
static_assert(lirf::InteractiveEnvironment<World>);
static_assert(lirf::InteractiveEnvironment<GuardedWorld>);
static_assert(std::same_as<lirf::FrameOf<GuardedWorld>, Vec<3>>);
static_assert(lirf::Classifier<lirf::SuccessClassifier<TinyNet>, Vec<3>>);
static_assert(lirf::RewardSource<TinyVice, World>);
static_assert(!lirf::RewardSource<lirf::Vice<lirf::Mlp<4, 8, 1>>, World>);  // judges 4-d frames
static_assert(lirf::RewardSource<lirf::GroundTruthReward, World>);
static_assert(!lirf::RewardSource<lirf::GroundTruthReward, lirf::Pendulum>);  // no success()
static_assert(lirf::SerializableState<MiniDoor::State> && lirf::SerializableState<Blob> &&
              lirf::SerializableState<Pair> && !lirf::SerializableState<int>);
static_assert(Composes<World, TinyTask, TinyVice, TinyProbe>);
static_assert(Composes<World, TinyTask, TinyVice, lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>>);  // Manual IRF
static_assert(!Composes<lirf::Pendulum, lirf::Sac<3, 1>, lirf::Vice<lirf::Mlp<3, 8, 1>>, lirf::Sac<3, 1>>);
static_assert(!Composes<World, lirf::Sac<3, 2>, TinyVice, TinyProbe>);           // task agent for another world
static_assert(!Composes<World, TinyTask, lirf::Vice<lirf::Mlp<12, 8, 1>>, TinyProbe>);  // D on histories
static_assert(!Composes<World, TinyTask, TinyVice, TinyTask>);                    // probe in the task's space

// ---- the toy world ---------------------------------------------------------------------------

TEST_CASE("MiniDoor aliases the latch modulo 90 degrees and only a locked door holds") {
  MiniDoor a, b;
  a.restore(MiniDoor::State(0, 5 * deg));
  b.restore(MiniDoor::State(0, 95 * deg));
  CHECK((a.observe() - b.observe()).norm() < 1e-6f);
  CHECK(a.success());
  CHECK_FALSE(b.success());
  // The probe's pull opens the unlocked door and not the locked one.
  auto pa = a.probe();
  auto pb = b.probe();
  pa.step(Vec<1>(0.7f));
  pb.step(Vec<1>(0.7f));
  CHECK(a.state()[0] == 0.0);
  CHECK(b.state()[0] == doctest::Approx(0.3));
  CHECK(a.success());
  // A yank rattles a locked latch loose, 15 degrees per step.
  for (int i = 0; i < 3; ++i) pa.step(Vec<1>(1.0f));
  CHECK_FALSE(a.success());
  CHECK(a.state()[1] == doctest::Approx(50 * deg));
  // The task turns 30 degrees per step and locks from the starting alias in three turns.
  MiniDoor w;
  w.restore(MiniDoor::State(0.5, 90 * deg));
  for (int i = 0; i < 3; ++i) w.step(Vec<2>(1.0f, -1.0f));
  CHECK(w.success());
  CHECK_THROWS_AS(w.restore(MiniDoor::State(2.0, 0)), lirf::Error);
}

TEST_CASE("SuccessGuard throws while armed and counts every call") {
  GuardedWorld env;
  env.restore(MiniDoor::State(0, 0));
  CHECK(env.success());
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_THROWS_WITH_AS(env.success(), doctest::Contains("ground truth"), lirf::Error);
  }
  CHECK(env.success());
  CHECK(env.base().calls() == 3);
}

TEST_CASE("check_success_rate reports the measured rate against the requirement") {
  lirf::Rng rng(3);
  MiniDoor env;
  auto push_only = lirf::testing::ConstantPolicy<Vec<3>, Vec<2>>{Vec<2>(1, 0)};
  auto expert = lirf::testing::scripted<Vec<3>, Vec<2>>([&](const Vec<3>&, lirf::Rng&) { return env.expert_action(); });
  const auto fail = lirf::testing::check_success_rate(env, push_only, 20, 0.5, rng);
  const auto pass = lirf::testing::check_success_rate(env, expert, 20, 0.9, rng);
  CHECK_FALSE(fail.passed);
  CHECK(fail.rate == 0.0);
  CHECK(contains(fail.message, "success rate 0 over 20 episodes (required >= 0.5)"));
  CHECK(pass.passed);
  CHECK(pass.rate == 1.0);
}

// ---- classifier ------------------------------------------------------------------------------

TEST_CASE("ClassifierConfig and the stage configs reject bad values naming the field") {
  auto rejects = [](auto cfg, auto mutate, const char* field) {
    mutate(cfg);
    const std::string text = error_text([&] { cfg.validate(); });
    CHECK_MESSAGE(contains(text, field), text);
  };
  using C = lirf::ClassifierConfig;
  rejects(C{}, [](C& c) { c.lr = std::nan(""); }, "lr");
  rejects(C{}, [](C& c) { c.batch_size = 1; }, "batch_size");
  rejects(C{}, [](C& c) { c.weight_decay = -1; }, "weight_decay");
  rejects(C{}, [](C& c) { c.mixup_alpha = 0; }, "mixup_alpha");
  rejects(C{}, [](C& c) { c.negative_capacity = 0; }, "negative_capacity");
  rejects(lirf::ViceConfig{}, [](lirf::ViceConfig& c) { c.train_every = 0; }, "train_every");
  rejects(lirf::TaskRewardConfig{}, [](lirf::TaskRewardConfig& c) { c.lambda = INFINITY; }, "lambda");
  using R = lirf::IrfRefreshConfig;
  rejects(R{}, [](R& c) { c.every = -1; }, "every");
  rejects(R{}, [](R& c) { c.steps = 0; }, "steps");
  rejects(R{}, [](R& c) { c.recent = 0; }, "recent");
  rejects(lirf::LirfPipelineConfig{}, [](lirf::LirfPipelineConfig& c) { c.irf_refresh.recent = -2; }, "recent");
  rejects(lirf::VerifyConfig{}, [](lirf::VerifyConfig& c) { c.max_iterations = 0; }, "max_iterations");
  rejects(lirf::VerifyConfig{}, [](lirf::VerifyConfig& c) { c.judge.threshold = 1; }, "threshold");
  rejects(lirf::GaifoConfig{}, [](lirf::GaifoConfig& c) { c.train_steps = -1; }, "train_steps");
  rejects(lirf::LirfPipelineConfig{}, [](lirf::LirfPipelineConfig& c) { c.negatives = 0; }, "negatives");
  rejects(lirf::LirfPipelineConfig{}, [](lirf::LirfPipelineConfig& c) { c.task.gamma = 2; }, "gamma");
  rejects(lirf::LirfPipelineConfig{}, [](lirf::LirfPipelineConfig& c) {
    c.lirf_task = c.task;
    c.lirf_task->exploration_correlation = 1;
  }, "exploration_correlation");
  rejects(lirf::LirfPipelineConfig{}, [](lirf::LirfPipelineConfig& c) { c.task_reward.retries = -1; }, "retries");
  CHECK_NOTHROW(C{}.validate());
  CHECK(C{}.lr == 3e-4);
  CHECK(C{}.batch_size == 256);
  CHECK(C{}.mixup);
  CHECK(lirf::TaskRewardConfig{}.lambda == 1000);
  CHECK(lirf::VerifyConfig{}.max_iterations == 10);
  lirf::Rng rng(1);
  C bad;
  bad.lr = 0;
  CHECK_THROWS_AS((lirf::SuccessClassifier<TinyNet>(bad, rng)), lirf::Error);
}

TEST_CASE("log D and log of one minus D come from the logit and stay finite") {
  lirf::Rng rng(1);
  lirf::SuccessClassifier<lirf::Mlp<1, 1>> d({}, rng);
  d.network().params() << 1, 0;  // f(o) = o
  for (float f : {-100.f, -20.f, -1.f, 0.f, 0.5f, 3.f, 20.f, 100.f}) {
    const Vec<1> o(f);
    CHECK(d.logit(o) == f);
    CHECK(std::isfinite(d.log_probability(o)));
    CHECK(std::isfinite(d.log_one_minus_probability(o)));
    CHECK(d.log_probability(o) - d.log_one_minus_probability(o) == doctest::Approx(f).epsilon(1e-5));
    CHECK(lirf::log_probability(d, o) == d.log_probability(o));
    if (std::abs(f) <= 3) {
      CHECK(d.log_probability(o) == doctest::Approx(std::log(d.probability(o))).epsilon(1e-5));
      CHECK(d.log_one_minus_probability(o) == doctest::Approx(std::log(1 - d.probability(o))).epsilon(1e-5));
    }
  }
  CHECK(d.log_one_minus_probability(Vec<1>(100)) == -100.f);
  CHECK(d.log_probability(Vec<1>(-100)) == -100.f);
}

TEST_CASE("classifier step descends the BCE gradient of a balanced batch") {
  lirf::Rng rng(3);
  lirf::ClassifierConfig cfg;
  cfg.batch_size = 2;  // one positive, one negative: the batch is known
  cfg.mixup = false;
  cfg.weight_decay = 0;
  cfg.lr = 1e-3;
  using Net = lirf::Mlp<2, 4, 1>;
  lirf::SuccessClassifier<Net> d(cfg, rng);
  const Vec<2> pos(0.3f, -0.8f), neg(-0.5f, 0.9f);
  d.add_positive(pos);
  d.add_negative(neg);
  auto loss = [&](const lirf::Vector& params) {
    Net n;
    n.params() = params;
    lirf::Matrix x(2, 2);
    x << pos, neg;
    typename Net::Cache c;
    const lirf::Matrix& f = n.forward(x, c);
    return 0.5 * (std::log1p(std::exp(-double(f(0, 0)))) + std::log1p(std::exp(double(f(0, 1)))));
  };
  const lirf::Vector before = d.network().params();
  const double l0 = loss(before);
  const auto& stats = d.train_step(rng);
  CHECK(stats.loss == doctest::Approx(l0).epsilon(1e-5));
  // Adam's first step moves each parameter by lr against the sign of its gradient.
  const lirf::Vector moved = d.network().params() - before;
  int checked = 0;
  for (Eigen::Index i = 0; i < before.size(); ++i) {
    lirf::Vector p = before, m = before;
    p[i] += 1e-3f;
    m[i] -= 1e-3f;
    const double g = (loss(p) - loss(m)) / 2e-3;
    if (std::abs(g) < 1e-3) continue;
    ++checked;
    CHECK_MESSAGE(moved[i] * g < 0, "parameter " << i);
    CHECK(std::abs(moved[i]) == doctest::Approx(1e-3).epsilon(0.01));
  }
  CHECK(checked > 5);
}

TEST_CASE("classifier separates shut from open doors and mixup draws are Beta distributed") {
  lirf::Rng rng(5);
  lirf::ClassifierConfig cfg;
  cfg.batch_size = 64;
  cfg.lr = 3e-3;
  lirf::SuccessClassifier<TinyNet> d(cfg, rng);
  lirf::Batch<3> shut(3, 50), open(3, 50);
  for (int j = 0; j < 50; ++j) {
    const float s = float(rng.uniform(-1, 1)), c = float(rng.uniform(-1, 1));
    shut.col(j) = Vec<3>(0, s, c);
    open.col(j) = Vec<3>(float(rng.uniform(0.3, 1)), s, c);
    d.add_positive(shut.col(j));
    d.add_negative(open.col(j));
  }
  for (int k = 0; k < 300; ++k) d.train_step(rng);
  const double acc = lirf::classifier_accuracy(d, shut, open);
  MESSAGE("shut vs open accuracy " << acc << " loss " << d.stats().loss);
  CHECK(acc >= 0.95);
  // Beta(1, 1) is uniform; Beta(0.4, 0.4) has variance 1 / (4 (2a + 1)).
  for (double a : {1.0, 0.4, 2.0}) {
    double sum = 0, sq = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double x = lirf::sample_symmetric_beta(a, rng);
      REQUIRE((x >= 0 && x <= 1));
      sum += x;
      sq += x * x;
    }
    const double mean = sum / n, var = sq / n - mean * mean;
    CHECK(mean == doctest::Approx(0.5).epsilon(0.02));
    CHECK(var == doctest::Approx(1.0 / (4 * (2 * a + 1))).epsilon(0.05));
  }
}

// ---- VICE ------------------------------------------------------------------------------------

TEST_CASE("Vice pays the selected reward and trains on the policy frames") {
  lirf::Rng rng(2);
  World env;
  lirf::ViceConfig cfg;
  cfg.classifier.batch_size = 8;
  cfg.train_every = 3;
  cfg.train_steps = 2;
  for (auto kind : {lirf::ViceRewardKind::logit, lirf::ViceRewardKind::log_probability,
                    lirf::ViceRewardKind::probability}) {
    cfg.reward = kind;
    TinyVice vice(cfg, rng);
    vice.add_positives(env, lirf::draw_positives(env, 5, rng));
    CHECK(vice.classifier().positives().size() == 5);
    env.reset(rng);
    const auto s = env.step(Vec<2>(0.3f, 0.1f));
    const Vec<3> f = lirf::frame(env);
    const Scalar logit = vice.classifier().logit(f);
    const Scalar r = vice.reward(env, s, 1, false);
    const Scalar expected = kind == lirf::ViceRewardKind::logit             ? logit
                            : kind == lirf::ViceRewardKind::log_probability ? lirf::log_sigmoid(logit)
                                                                            : lirf::sigmoid(logit);
    CHECK(r == expected);
    CHECK(vice.classifier().negatives().size() == 1);
    vice.reward(env, s, 2, false);
    CHECK(vice.classifier().stats().updates == 0);
    vice.reward(env, s, 3, false);  // every third step: two classifier updates
    CHECK(vice.classifier().stats().updates == 2);
  }
}

TEST_CASE("VICE reward and classifier updates do not allocate once sized") {
  lirf::Rng rng(4);
  World env;
  lirf::ViceConfig cfg;
  cfg.classifier.batch_size = 32;
  cfg.train_every = 1;
  TinyVice vice(cfg, rng);
  vice.add_positives(env, lirf::draw_positives(env, 10, rng));
  env.reset(rng);
  auto s = env.step(Vec<2>(0.5f, 0.2f));
  vice.reward(env, s, 1, false);  // sizes the network caches
  const long before = heap_allocations();
  for (int t = 2; t < 30; ++t) {
    s = env.step(Vec<2>(0.1f, -0.3f));
    vice.reward(env, s, t, false);
  }
  CHECK(heap_allocations() - before == 0);
  CHECK(vice.classifier().stats().updates == 29);
}

// ---- negatives and the IRF POMDP -------------------------------------------------------------

TEST_CASE("negatives are the final states of task rollouts") {
  lirf::Rng rng(6);
  World env;
  auto still = lirf::testing::scripted<Vec<12>, Vec<2>>([](const Vec<12>&, lirf::Rng&) { return Vec<2>(1, 0); });
  const auto n = lirf::collect_negatives(env, still, 5, rng);
  REQUIRE(n.size() == 5);
  for (const auto& s : n) {
    CHECK(s[0] == 0.0);                       // pushed shut
    CHECK(std::abs(s[1] - 90 * deg) <= 10 * deg + 1e-9);  // latch untouched: unlocked
  }
  CHECK_THROWS_AS(lirf::collect_negatives(env, still, 0, rng), lirf::Error);
}

// A policy that pushes the door shut when asked for its mode and does nothing when sampled.
struct ModeCloses {
  using Observation = Vec<12>;
  using Action = Vec<2>;
  Action act(const Observation&, lirf::Rng&, bool deterministic) const {
    return deterministic ? Action(1, 0) : Action(0, 0);
  }
};

TEST_CASE("negatives from sampled mode and mixed rollouts") {
  lirf::Rng rng(6);
  World env;
  ModeCloses policy;
  auto closed = [](const MiniDoor::State& s) { return s[0] == 0.0; };
  for (const auto& s : lirf::collect_negatives(env, policy, 4, rng, lirf::NegativeRollouts::sampled)) CHECK_FALSE(closed(s));
  for (const auto& s : lirf::collect_negatives(env, policy, 4, rng, lirf::NegativeRollouts::mode)) CHECK(closed(s));
  const auto mixed = lirf::collect_negatives(env, policy, 6, rng, lirf::NegativeRollouts::mixed);
  REQUIRE(mixed.size() == 6);
  for (std::size_t i = 0; i < mixed.size(); ++i) CHECK(closed(mixed[i]) == (i % 2 == 1));  // sampled, mode, ...
  CHECK_THROWS_WITH_AS(lirf::collect_negatives(env, policy, 2, rng, static_cast<lirf::NegativeRollouts>(7)),
                       doctest::Contains("NegativeRollouts"), lirf::Error);
}

TEST_CASE("Eq 1 pays log D for sigma in P and log of one minus D for sigma in N") {
  lirf::Rng rng(1);
  MiniDoor world;
  const std::vector<MiniDoor::State> p{MiniDoor::State(0, 0)};
  // N is a label of origin: the second negative is in fact locked and is still paid as N.
  const std::vector<MiniDoor::State> n{MiniDoor::State(0, 90 * deg), MiniDoor::State(0, 0)};
  lirf::IrfPomdp<MiniDoor> irf(world, p, n);
  SliderD d;
  lirf::IrfReward<SliderD> reward(d);
  auto probe = pull(0.7f);
  const double shut_logit = 1.0, open_logit = 10 * (0.1 - 0.3);
  double seen_locked_negative = 0;
  for (int e = 0; e < 6; ++e) {
    auto o = irf.reset(rng);
    CHECK(irf.positive() == (e % 2 == 0));
    const bool locked = world.locked();
    for (int t = 1; t <= MiniDoor::Probe::horizon; ++t) {
      const auto s = irf.step(probe.act(o, rng, true));
      CHECK(s.terminal == (t == MiniDoor::Probe::horizon));
      const Scalar r = reward.reward(irf, s, t, s.terminal);
      CHECK(r == lirf::irf_reward(d, lirf::frame(world), irf.positive()));
      if (irf.positive()) {
        CHECK(r == doctest::Approx(-std::log1p(std::exp(-shut_logit))));  // log sigmoid(1)
      } else if (locked) {
        seen_locked_negative += 1;
        CHECK(r == doctest::Approx(-std::log1p(std::exp(shut_logit))));  // log(1 - sigmoid(1))
      } else if (t == 1) {
        CHECK(r == doctest::Approx(-std::log1p(std::exp(open_logit))));  // opened to p = 0.3
      }
      o = s.observation;
    }
  }
  CHECK(seen_locked_negative > 0);
  CHECK(irf.report().episodes == 6);
  CHECK(irf.report().positive_episodes == 3);
}

TEST_CASE("destroyed positives are replaced and counted only by the ground-truth keeper") {
  lirf::Rng rng(2);
  GuardedWorld world;
  const auto p = lirf::draw_positives(world, 4, rng);
  const std::vector<MiniDoor::State> n{MiniDoor::State(0, 90 * deg)};
  auto yank = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(1.0f)};
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  auto run = [&](auto& probe, auto keeper) {
    lirf::IrfPomdp<GuardedWorld, decltype(keeper)> irf(world, p, n, keeper);
    for (int e = 0; e < 10; ++e) {
      auto o = irf.reset(rng);
      for (int t = 0; t < 3; ++t) o = irf.step(probe.act(o, rng, true)).observation;
    }
    irf.settle(rng);
    return std::make_pair(irf.report(), irf.positives());
  };
  // Three yanks always rattle a centred latch loose: every positive episode destroys one.
  const auto [yanked, p_after] = run(yank, lirf::ReplaceDestroyedExamples{});
  CHECK(yanked.positive_episodes == 5);
  CHECK(yanked.positives_replaced == 5);
  for (const auto& s : p_after) {
    world.restore(s);
    CHECK(world.success());  // replaced by fresh examples
  }
  const auto [gentled, unused] = run(gentle, lirf::ReplaceDestroyedExamples{});
  CHECK(gentled.positives_replaced == 0);
  // The default keeper never reads ground truth, even when the probe destroys everything.
  lirf::testing::ArmedScope armed(world.base());
  const auto [restored, same] = run(yank, lirf::RestoreExamples{});
  CHECK(restored.positives_replaced == 0);
  CHECK(same.size() == p.size());
  CHECK_THROWS_AS(run(yank, lirf::ReplaceDestroyedExamples{}), lirf::Error);
}

TEST_CASE("evaluate_irf scores pulling against passive judging on aliased examples") {
  lirf::Rng rng(3);
  World world;
  std::vector<MiniDoor::State> examples;
  for (int i = 0; i < 10; ++i) {
    examples.push_back(world.sample_success(rng));
    examples.push_back(MiniDoor::State(0, rng.uniform(80, 100) * deg));  // aliased failures
  }
  SliderD d;
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  auto yank = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(1.0f)};
  const auto passive = lirf::evaluate_single_frame(world, d, examples);
  const auto pulled = lirf::evaluate_irf(world, gentle, d, examples, rng);
  const auto yanked = lirf::evaluate_irf(world, yank, d, examples, rng);
  CHECK(passive.accuracy == 0.5);
  CHECK(pulled.accuracy == 1.0);
  CHECK(pulled.positives == 10);
  CHECK(pulled.positives_destroyed == 0);
  CHECK(yanked.positives_destroyed == 10);
  CHECK(yanked.positive_accuracy == 0.0);
}

// ---- Eq. 2 and Alg. 2 ------------------------------------------------------------------------

TEST_CASE("LIRF pays D for t below T and D plus lambda D of o star at T") {
  lirf::Rng rng(1);
  MiniDoor env;
  SliderD d;
  auto probe = pull(0.7f);
  lirf::TaskRewardConfig cfg;
  lirf::TaskReward<SliderD, PullProbe> reward(d, probe, cfg, rng.split());
  const Scalar shut = lirf::sigmoid(1.0f);
  for (double theta : {0.0, 90 * deg}) {
    env.restore(MiniDoor::State(0, theta));
    const lirf::Step<Vec<3>> s{env.observe(), 0, false};
    CHECK(reward.reward(env, s, 3, false) == shut);          // dense term only
    CHECK(env.state()[0] == 0.0);                            // no probing before T
    const Scalar r = reward.reward(env, s, MiniDoor::horizon, true);
    // Locked: the pull leaves it shut (D* = D(shut)); unlocked: 3 pulls open it to 0.9.
    const Scalar d_star = theta == 0.0 ? shut : lirf::sigmoid(10 * (0.1f - 0.9f));
    CHECK(r == doctest::Approx(shut + 1000 * d_star));
    CHECK(reward.stats().last_d_star == doctest::Approx(d_star));
  }
  CHECK(reward.stats().episodes == 2);
  lirf::TaskRewardConfig none;
  none.lambda = 0;
  lirf::TaskReward<SliderD, PullProbe> dense(d, probe, none, rng.split());
  env.restore(MiniDoor::State(0, 0));
  CHECK(dense.reward(env, {env.observe(), 0, false}, 8, true) == shut);
}

namespace {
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
}  // namespace

TEST_CASE("Verify-aware training re-performs from the world the probe left after a failed verdict") {
  const SliderD d;
  auto probe = pull(0.7f);
  lirf::Rng rng(4);
  SUBCASE("a lock on the second attempt ends the streak") {
    // Start at 80-100 degrees: one turn leaves 50-70 (the pull opens the door: D* low), the
    // re-perform turns it to 20-40 and locks (D* = D(shut) > 0.5), then a fresh reset.
    CountingDoor env;
    ScriptedLearner pi_t;
    lirf::TaskRewardConfig cfg;
    cfg.retries = 9;
    const auto stats = lirf::train_lirf(env, pi_t, d, probe, cfg, 8 * MiniDoor::horizon, rng);
    CHECK(stats.episodes == 8);
    CHECK(stats.retried == 4);
    CHECK(env.resets == 4 + 1);  // the loop begins a ninth episode after the last step
    REQUIRE(pi_t.starts.size() == 8);
    for (std::size_t e = 1; e < 8; e += 2) {
      // Three pulls of 0.3 opened the slider to 0.9; the latch is where the first attempt left it.
      CHECK(pi_t.starts[e][0] == doctest::Approx(0.9));
      CHECK(pi_t.starts[e - 1][0] >= 0.5f);
    }
  }
  SUBCASE("never more than `retries` re-performs in a row") {
    CountingDoor env;
    ScriptedLearner idle;
    idle.turn = 0;  // never locks
    lirf::TaskRewardConfig cfg;
    cfg.retries = 2;
    const auto stats = lirf::train_lirf(env, idle, d, probe, cfg, 9 * MiniDoor::horizon, rng);
    CHECK(stats.retried == 6);  // reset, again, again; three times
    CHECK(env.resets == 3 + 1);
  }
  SUBCASE("retries = 0 is Alg. 1: every episode from reset") {
    CountingDoor env;
    ScriptedLearner idle;
    idle.turn = 0;
    const auto stats = lirf::train_lirf(env, idle, d, probe, {}, 5 * MiniDoor::horizon, rng);
    CHECK(stats.retried == 0);
    CHECK(env.resets == 5 + 1);
  }
  SUBCASE("bad settings name the field") {
    lirf::TaskRewardConfig bad;
    bad.retries = -1;
    CHECK(contains(error_text([&] { bad.validate(); }), "retries"));
    bad.retries = 1;
    bad.judge.threshold = 1;
    CHECK(contains(error_text([&] { bad.validate(); }), "threshold"));
  }
}

TEST_CASE("a re-perform after a refresh round starts from the world the probe left") {
  // The refresh trains pi_R on restored examples, which moves the world; the re-perform must
  // start from the probe's outcome all the same. The reference pays the same verdict without
  // refreshing, through a copy of the same pi_R.
  lirf::Rng rng(6);
  World env;
  TinyProbe pi_r(tiny_sac(), rng);
  TinyProbe same = pi_r;
  const SliderD d;
  const auto p = lirf::draw_positives(env, 4, rng);
  std::vector<MiniDoor::State> n{MiniDoor::State(0, 60 * deg), MiniDoor::State(1, 90 * deg)};
  lirf::IrfRefreshConfig every_episode;
  every_episode.every = 1;
  every_episode.steps = 2 * MiniDoor::Probe::horizon;
  lirf::TaskRewardConfig cfg;
  cfg.retries = 1;
  cfg.judge.threshold = Scalar(0.999);  // whatever this untrained probe does, re-perform
  lirf::RefreshedTaskReward<World, TinyProbe, SliderD> refreshed(
      d, pi_r, cfg, lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, n, every_episode, rng.split()),
      lirf::Rng(11));
  lirf::TaskReward<SliderD, TinyProbe> plain(d, same, cfg, lirf::Rng(11));
  const MiniDoor::State s_T(0, 60 * deg);
  env.restore(s_T);
  const lirf::Step<World::Observation> step{env.observe(), 0, true};
  plain.reward(env, step, MiniDoor::horizon, true);
  const MiniDoor::State after_probe = env.state();
  env.restore(s_T);
  refreshed.reward(env, step, MiniDoor::horizon, true);
  CHECK(refreshed.refresh().stats().refreshes == 1);
  CHECK(refreshed.stats().last_d_star == plain.stats().last_d_star);
  CHECK(env.state() == after_probe);
  CHECK(refreshed.resume_next(env));
  CHECK_FALSE(refreshed.resume_next(env));  // asked once per episode
}

TEST_CASE("IRF and LIRF rewards do not allocate once sized") {
  lirf::Rng rng(5);
  World env;
  TinyProbe pi_r(tiny_sac(), rng);
  SliderD d;
  lirf::TaskReward<SliderD, TinyProbe> lirf_reward(d, pi_r, {}, rng.split());
  lirf::IrfPomdp<World> irf(env, {MiniDoor::State(0, 0)}, {MiniDoor::State(0, 90 * deg)});
  lirf::IrfReward<SliderD> irf_reward(d);
  auto run = [&] {
    env.reset(rng);
    auto s = env.step(Vec<2>(0.5f, 0.f));
    lirf_reward.reward(env, s, 1, false);
    lirf_reward.reward(env, s, 8, true);
    auto o = irf.reset(rng);
    for (int t = 1; t <= 3; ++t) {
      const auto ps = irf.step(pi_r.act(o, rng, false));
      irf_reward.reward(irf, ps, t, ps.terminal);
      o = ps.observation;
    }
  };
  run();
  const long before = heap_allocations();
  for (int i = 0; i < 10; ++i) run();
  CHECK(heap_allocations() - before == 0);
}

namespace {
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
}  // namespace

TEST_CASE("verify stops once D of o star exceeds one half and keeps the world between rounds") {
  lirf::Rng rng(1);
  MiniDoor env;
  env.restore(MiniDoor::State(1, 90 * deg));
  TurnOncePolicy pi_t;
  auto pi_r = pull(0.7f);
  SliderD d;
  std::vector<Scalar> seen;
  const auto r = lirf::perform_and_verify(env, pi_t, pi_r, d, rng, {},
                                          [&](const lirf::VerifyIteration& it) { seen.push_back(it.d_star); });
  // 90 -> 60 (unlocked: the pull opens it, D* low) -> 30 (locked: D* = D(shut)).
  CHECK(r.claimed_success);
  CHECK(r.iterations == 2);
  REQUIRE(seen.size() == 2);
  CHECK(seen[0] < 0.5f);
  CHECK(seen[1] == lirf::sigmoid(1.0f));
  CHECK(r.d_star == seen[1]);
  CHECK(pi_t.episodes == 2);
  CHECK(env.success());
}

TEST_CASE("verify gives up after ten iterations") {
  lirf::Rng rng(1);
  MiniDoor env;
  env.restore(MiniDoor::State(1, 90 * deg));
  auto idle = lirf::testing::ConstantPolicy<Vec<3>, Vec<2>>{};
  auto pi_r = pull(0.7f);
  SliderD d;
  const auto r = lirf::perform_and_verify(env, idle, pi_r, d, rng);
  CHECK_FALSE(r.claimed_success);
  CHECK(r.iterations == 10);
  lirf::VerifyConfig three;
  three.max_iterations = 3;
  lirf::Verifier verifier(idle, pi_r, d, three);
  CHECK(verifier.run(env, rng).iterations == 3);
}

// Pulls the slider open on its first step and pushes it shut again on the second: o* alone
// looks like a locked door whatever the latch.
struct PullThenShut {
  using Observation = Vec<1>;
  using Action = Vec<1>;
  int t = 0;
  void begin_episode() { t = 0; }
  Action act(const Observation&, lirf::Rng&, bool) {
    const int now = t++;
    return Action(now == 0 ? 0.7f : now == 1 ? -1.0f : 0.0f);
  }
};

TEST_CASE("the least verdict sees a door the probe opened and shut again") {
  lirf::Rng rng(2);
  MiniDoor env;
  SliderD d;
  PullThenShut probe;
  const Scalar shut = lirf::sigmoid(1.0f), opened = lirf::sigmoid(10 * (0.1f - 0.3f));
  for (double theta : {0.0, 90 * deg}) {
    CAPTURE(theta);
    env.restore(MiniDoor::State(0, theta));
    CHECK(lirf::probe_verdict(env, probe, d, rng) == shut);  // final frame: shut again either way
    CHECK(env.state()[0] == 0.0);
    env.restore(MiniDoor::State(0, theta));
    const Scalar least = lirf::probe_verdict(env, probe, d, rng, lirf::Judge{lirf::IrfVerdict::least});
    CHECK(least == (theta == 0.0 ? shut : opened));  // a locked slider never moved
  }
  // The same choice reaches Eq. 2, Verify, the IRF figures and the threshold calibration.
  lirf::TaskRewardConfig cfg;
  cfg.judge.verdict = lirf::IrfVerdict::least;
  lirf::TaskReward<SliderD, PullThenShut> reward(d, probe, cfg, rng.split());
  env.restore(MiniDoor::State(0, 90 * deg));
  CHECK(reward.reward(env, {env.observe(), 0, false}, MiniDoor::horizon, true) ==
        doctest::Approx(shut + 1000 * opened));
  std::vector<MiniDoor::State> examples = {MiniDoor::State(0, 0), MiniDoor::State(0, 90 * deg)};
  CHECK(lirf::evaluate_irf(env, probe, d, examples, rng).accuracy == 0.5);
  CHECK(lirf::evaluate_irf(env, probe, d, examples, rng, lirf::Judge{lirf::IrfVerdict::least}).accuracy == 1.0);
  const auto tau = lirf::calibrate_threshold(env, probe, d, {examples[0]}, {examples[1]}, rng,
                                             lirf::Judge{lirf::IrfVerdict::least});
  CHECK(tau.balanced_accuracy() == 1.0);
  lirf::VerifyConfig vc;
  vc.judge.verdict = lirf::IrfVerdict::least;
  vc.max_iterations = 3;
  TurnOncePolicy pi_t;
  env.restore(MiniDoor::State(0, 90 * deg));
  const auto r = lirf::perform_and_verify(env, pi_t, probe, d, rng, vc);
  CHECK(r.claimed_success);  // 90 -> 60 (seen open: go on) -> 30 (locked)
  CHECK(r.iterations == 2);
  // A verdict that is not one of the two is refused wherever it is configured.
  const auto bad = static_cast<lirf::IrfVerdict>(5);
  CHECK_THROWS_WITH_AS(lirf::probe_verdict(env, probe, d, rng, lirf::Judge{bad}), doctest::Contains("verdict"), lirf::Error);
  lirf::TaskRewardConfig bad_lirf;
  bad_lirf.judge.verdict = bad;
  CHECK_THROWS_WITH_AS(bad_lirf.validate(), doctest::Contains("TaskRewardConfig"), lirf::Error);
  lirf::VerifyConfig bad_verify;
  bad_verify.judge.verdict = bad;
  CHECK_THROWS_WITH_AS(bad_verify.validate(), doctest::Contains("VerifyConfig"), lirf::Error);
}

TEST_CASE("evaluate_verify reports ground truth success against the iteration budget") {
  lirf::Rng rng(2);
  MiniDoor env;
  TurnOncePolicy pi_t;
  auto pi_r = pull(0.7f);
  SliderD d;
  const auto ev = lirf::evaluate_verify(env, pi_t, pi_r, d, 40, rng);
  // From 90 +- 10: one turn leaves it unlocked, the second locks it (unless it stops at 40).
  CHECK(ev.success_by_budget.size() == 10);
  CHECK(ev.success_by_budget[0] == 0.0);
  CHECK(ev.success_by_budget[1] >= 0.9);
  CHECK(ev.success_rate >= 0.9);
  CHECK(ev.false_claim_rate == 0.0);
  CHECK(ev.mean_iterations >= 2.0);
  int total = 0;
  for (int h : ev.iterations_histogram) total += h;
  CHECK(total == 40);
  CHECK(ev.iterations_histogram[0] == 0);
}

// ---- the calibrated threshold ----------------------------------------------------------------

TEST_CASE("best threshold separates the scores at the middle of the widest gap") {
  const auto c = lirf::best_threshold({0.45f, 0.55f, 0.6f}, {0.01f, 0.02f, 0.4f});
  CHECK(c.threshold == doctest::Approx(0.425));
  CHECK(c.positive_rate == 1.0);
  CHECK(c.negative_rate == 1.0);
  // Two thresholds tie at 0.75: the upper of the two is taken.
  const auto t = lirf::best_threshold({0.3f, 0.8f}, {0.1f, 0.5f});
  CHECK(t.threshold == doctest::Approx(0.65));
  CHECK(t.balanced_accuracy() == 0.75);
  // Saturated scores: the threshold stays below 1, as VerifyConfig requires.
  const auto top = lirf::best_threshold({1.0f, 1.0f}, {0.2f});
  CHECK(top.threshold == doctest::Approx(0.6));
  CHECK_NOTHROW(lirf::VerifyConfig{10, lirf::Judge{.threshold = top.threshold}, true}.validate());
}

TEST_CASE("best threshold is never beaten by any other threshold on overlapping scores") {
  lirf::Rng rng(5);
  std::vector<Scalar> pos, neg;
  for (int i = 0; i < 60; ++i) pos.push_back(static_cast<Scalar>(rng.uniform(0.3, 0.9)));
  for (int i = 0; i < 90; ++i) neg.push_back(static_cast<Scalar>(rng.uniform(0.0, 0.5)));
  const auto c = lirf::best_threshold(pos, neg);
  auto balanced = [&](Scalar t) {
    double tp = 0, tn = 0;
    for (Scalar p : pos) tp += p > t;
    for (Scalar n : neg) tn += n <= t;
    return 0.5 * (tp / pos.size() + tn / neg.size());
  };
  CHECK(c.balanced_accuracy() == doctest::Approx(balanced(c.threshold)));
  CHECK(c.balanced_accuracy() > 0.8);
  double best_on_grid = 0;
  for (int k = 0; k < 1000; ++k) best_on_grid = std::max(best_on_grid, balanced(static_cast<Scalar>(k) / 1000));
  CHECK(best_on_grid <= c.balanced_accuracy() + 1e-12);
}

TEST_CASE("best threshold rejects empty sets and scores outside zero to one") {
  CHECK(contains(error_text([] { lirf::best_threshold({}, {0.1f}); }), "need at least one positive score"));
  CHECK(contains(error_text([] { lirf::best_threshold({0.9f}, {}); }), "need at least one negative score"));
  CHECK(contains(error_text([] { lirf::best_threshold({1.5f}, {0.1f}); }), "positive scores must be in [0, 1]"));
  CHECK(contains(error_text([] { lirf::best_threshold({0.9f}, {std::nanf("")}); }), "negative scores must be in [0, 1]"));
}

TEST_CASE("a calibrated threshold keeps the successes a shy D puts under one half") {
  // D(shut) = 0.45: the gentle pull leaves a locked door shut, so 0.5 calls every success a failure.
  struct ShyD {
    Scalar logit(const Vec<3>& o) const { return 10 * (Scalar(0.1) - o[0]) - Scalar(1.2); }
    Scalar probability(const Vec<3>& o) const { return lirf::sigmoid(logit(o)); }
  } d;
  lirf::Rng rng(4);
  GuardedWorld world;
  std::vector<MiniDoor::State> p, n;
  for (int i = 0; i < 10; ++i) {
    p.push_back(world.sample_success(rng));
    n.push_back(MiniDoor::State(0, rng.uniform(80, 100) * deg));  // shut, unlocked: the pull opens it
  }
  auto gentle = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>{Vec<1>(0.7f)};
  lirf::JudgeCalibration c;
  {
    lirf::testing::ArmedScope armed(world.base());  // calibration reads no ground truth
    c = lirf::calibrate_threshold(world, gentle, d, p, n, rng);
  }
  CHECK(world.base().calls() == 0);
  CHECK(c.judge.threshold < 0.45f);
  CHECK(c.judge.threshold > 0.1f);
  CHECK(c.positive_rate == 1.0);
  CHECK(c.negative_rate == 1.0);
  std::vector<MiniDoor::State> examples = p;
  examples.insert(examples.end(), n.begin(), n.end());
  CHECK(lirf::evaluate_irf(world, gentle, d, examples, rng).positive_accuracy == 0.0);
  CHECK(lirf::evaluate_irf(world, gentle, d, examples, rng, c.judge).accuracy == 1.0);
  // Verify with it stops on the first success instead of running out of iterations.
  MiniDoor env;
  TurnOncePolicy pi_t;
  auto pull_once = pull(0.7f);
  env.restore(MiniDoor::State(1, 90 * deg));
  CHECK(lirf::perform_and_verify(env, pi_t, pull_once, d, rng).iterations == 10);
  env.restore(MiniDoor::State(1, 90 * deg));
  const auto r = lirf::perform_and_verify(env, pi_t, pull_once, d, rng, lirf::VerifyConfig{10, c.judge, true});
  CHECK(r.claimed_success);
  CHECK(r.iterations == 2);
  CHECK(env.success());
  CHECK(contains(error_text([&] { lirf::calibrate_threshold(world, gentle, d, {}, n, rng); }),
                 "need at least one positive example"));
}

// ---- baselines -------------------------------------------------------------------------------

TEST_CASE("the GT state reward pays for success only") {
  MiniDoor env;
  lirf::GroundTruthReward every;
  lirf::GroundTruthReward at_end{lirf::GroundTruthReward::When::last_step};
  env.restore(MiniDoor::State(0, 0));
  const lirf::Step<Vec<3>> s{env.observe(), 0, false};
  CHECK(every.reward(env, s, 1, false) == 1);
  CHECK(at_end.reward(env, s, 1, false) == 0);
  CHECK(at_end.reward(env, s, 8, true) == 1);
  env.restore(MiniDoor::State(0, 90 * deg));
  CHECK(every.reward(env, s, 1, false) == 0);
}

TEST_CASE("GAIfO judges frame pairs of the expert against the policy") {
  lirf::Rng rng(3);
  World env;
  lirf::GaifoConfig cfg;
  cfg.discriminator.batch_size = 16;
  cfg.train_every = 2;
  lirf::Gaifo<lirf::Mlp<6, 16, 16, 1>> gaifo(cfg, rng);
  CHECK_THROWS_AS(lirf::train_gaifo(env, *std::make_unique<TinyTask>(tiny_sac(), rng), gaifo, 10, rng), lirf::Error);
  // A scripted expert that reads the world; its demonstrations lock the door.
  auto expert = [](const World& w, lirf::Rng&) { return w.base().expert_action(); };
  gaifo.collect_demonstrations(env, expert, 3, rng);
  CHECK(gaifo.demonstrations() == 3);
  CHECK(gaifo.discriminator().positives().size() == 3 * World::horizon);
  CHECK(env.base().success());
  // The reward sees (o, o') through FramePairs.
  lirf::FramePairs<World> pairs(env);
  pairs.reset(rng);
  const Vec<3> before = lirf::frame(env);
  const auto s = pairs.step(Vec<2>(0.5f, 0.5f));
  CHECK(pairs.previous_frame() == before);
  const Scalar r = gaifo.reward(pairs, s, 1, false);
  CHECK(r == gaifo.discriminator().log_probability(decltype(gaifo)::pair(before, lirf::frame(env))));
  CHECK(gaifo.discriminator().negatives().size() == 1);
  TinyTask agent(tiny_sac(), rng);
  lirf::train_gaifo(env, agent, gaifo, 100, rng);
  CHECK(gaifo.discriminator().negatives().size() == 101);
  CHECK(gaifo.discriminator().stats().updates == 50);
}

// ---- checkpoints -----------------------------------------------------------------------------

TEST_CASE("learners round trip through a checkpoint bit for bit") {
  TempDir dir("reward_learners");
  lirf::Rng rng(8);
  World env;
  TinyTask agent(tiny_sac(), rng);
  lirf::ViceConfig vc;
  vc.classifier.batch_size = 16;
  TinyVice vice(vc, rng);
  lirf::train_vice(env, agent, vice, lirf::draw_positives(env, 5, rng), 200, rng);
  REQUIRE(agent.stats().updates > 0);
  REQUIRE(vice.classifier().stats().updates > 0);
  lirf::CheckpointWriter w;
  lirf::save_learner(w, "task", agent);
  lirf::save_learner(w, "d", vice.classifier());
  lirf::save_frames(w, "d/frames", vice.classifier());
  w.write(dir.path / "l.ckpt");

  lirf::Rng other(99);
  TinyTask agent2(tiny_sac(), other);
  TinyVice vice2(vc, other);
  CHECK(learned_numbers(agent2) != learned_numbers(agent));
  const lirf::CheckpointReader r(dir.path / "l.ckpt");
  lirf::load_learner(r, "task", agent2);
  lirf::load_learner(r, "d", vice2.classifier());
  lirf::load_frames(r, "d/frames", vice2.classifier());
  const auto a = learned_numbers(agent), b = learned_numbers(agent2);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK((a[i].array() == b[i].array()).all());
  CHECK(learned_numbers(vice.classifier()) == learned_numbers(vice2.classifier()));
  CHECK(vice2.classifier().negatives().contents() == vice.classifier().negatives().contents());
  CHECK(vice2.classifier().positives().contents() == vice.classifier().positives().contents());
  CHECK(vice2.classifier().stats().updates == vice.classifier().stats().updates);
  // Same numbers, same behaviour.
  lirf::Rng r1(5), r2(5);
  const Vec<12> o = Vec<12>::Constant(0.2f);
  CHECK(agent.act(o, r1, false) == agent2.act(o, r2, false));
}

TEST_CASE("states round trip through the StateCodec customisation point") {
  TempDir dir("reward_states");
  lirf::Rng rng(1);
  MiniDoor world;
  std::vector<MiniDoor::State> doors;
  for (int i = 0; i < 7; ++i) doors.push_back(MiniDoor::State(rng.uniform(), rng.uniform(-3, 3)));
  const std::vector<Blob> blobs{{0.1, 0.2f}, {-1e300, 3.5e-38f}};
  const std::vector<Pair> pairs{{3, 0.25}, {-7, 1e-310}};
  lirf::CheckpointWriter w;
  lirf::put_states(w, "doors", doors);
  lirf::put_states(w, "blobs", blobs);
  lirf::put_states(w, "pairs", pairs);
  lirf::put_states(w, "none", std::vector<MiniDoor::State>{});
  w.write(dir.path / "s.ckpt");
  const lirf::CheckpointReader r(dir.path / "s.ckpt");
  CHECK(lirf::get_states<MiniDoor::State>(r, "doors") == doors);
  const auto b = lirf::get_states<Blob>(r, "blobs");
  CHECK((b[1].a == blobs[1].a && b[1].b == blobs[1].b && b[0].b == blobs[0].b));
  const auto p = lirf::get_states<Pair>(r, "pairs");
  CHECK((p[0].i == 3 && p[1].i == -7 && p[1].x == 1e-310));
  CHECK(lirf::get_states<MiniDoor::State>(r, "none").empty());
  CHECK_THROWS_WITH_AS(lirf::get_states<Eigen::Vector3d>(r, "doors"), doctest::Contains("state size"), lirf::Error);
}

TEST_CASE("bad checkpoints are rejected when loading learners and pipelines") {
  TempDir dir("reward_bad");
  lirf::Rng rng(2);
  TinyTask agent(tiny_sac(), rng);
  lirf::CheckpointWriter w;
  lirf::save_learner(w, "task", agent);
  w.write(dir.path / "task.ckpt");
  const lirf::CheckpointReader r(dir.path / "task.ckpt");
  // Another network shape.
  lirf::Sac<12, 2, lirf::Mlp<12, 8, 4>, lirf::Mlp<14, 8, 1>> smaller(tiny_sac(), rng);
  CHECK(contains(error_text([&] { lirf::load_learner(r, "task", smaller); }), "shape mismatch"));
  // Another prefix.
  CHECK(contains(error_text([&] { lirf::load_learner(r, "probe", agent); }), "no entry named 'probe/actor'"));
  // A torn file and a flipped byte.
  const auto path = dir.path / "task.ckpt";
  std::vector<char> bytes(fs::file_size(path));
  std::ifstream(path, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  std::ofstream(dir.path / "torn.ckpt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(dir.path / "flipped.ckpt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  World env;
  TinyLirf a(env, tiny_pipeline());
  CHECK(contains(error_text([&] { a.load(dir.path / "torn.ckpt"); }), "truncated"));
  CHECK(contains(error_text([&] { a.load(dir.path / "flipped.ckpt"); }), "checksum"));
  CHECK(contains(error_text([&] { a.load(dir.path / "task.ckpt"); }), "not a LIRF pipeline checkpoint"));
  CHECK(contains(error_text([&] { a.load(dir.path / "missing.ckpt"); }), "cannot open"));
  CHECK(a.stages_done() == lirf::Stage::none);
}

// ---- the pipeline ----------------------------------------------------------------------------

TEST_CASE("pipeline stages run in order and report what they produced") {
  World env;
  TinyLirf lirf(env, tiny_pipeline());
  CHECK(contains(error_text([&] { lirf.run_irf(); }), "needs stage 'negatives'"));
  lirf.run_vice();
  CHECK(lirf.stages_done() == lirf::Stage::vice);
  CHECK(lirf.positives().size() == 12);
  CHECK(lirf.initial_task_policy().steps() == 240);
  CHECK(lirf.classifier().negatives().size() == 240);
  CHECK(lirf.classifier().stats().updates == 60);
  lirf.run_negatives();
  CHECK(lirf.negatives().size() == 6);
  lirf::Rng crng(9);
  CHECK(contains(error_text([&] { lirf.calibrate_threshold(crng); }), "needs stage 'irf' done"));
  lirf.run_irf();
  // The pipeline's calibration is the free function on its pi_R, D, P and N.
  lirf::Rng a(9), b(9);
  const auto mine = lirf.calibrate_threshold(a);
  const auto direct =
      lirf::calibrate_threshold(env, lirf.probe_policy(), lirf.classifier(), lirf.positives(), lirf.negatives(), b);
  CHECK(mine.judge.threshold == direct.judge.threshold);
  CHECK(mine.balanced_accuracy() == direct.balanced_accuracy());
  CHECK(mine.judge.threshold >= 0);
  CHECK(mine.judge.threshold < 1);
  CHECK(lirf.irf_report().episodes == 40);
  CHECK(lirf.irf_report().positive_episodes == 20);
  CHECK(lirf.probe_policy().steps() == 120);
  lirf.run_lirf();
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.task_policy().steps() == 240);
  CHECK(contains(error_text([&] { lirf.run_vice(); }), "needs stage 'none'"));
}

TEST_CASE("stage 4's pi T learns with lirf_task when it is set and pi T0 with task") {
  World env;
  auto cfg = tiny_pipeline(5);
  {
    TinyLirf same(env, cfg);
    CHECK(same.task_policy().config().exploration_correlation == 0);
  }
  cfg.lirf_task = cfg.task;
  cfg.lirf_task->exploration_correlation = 0.8;
  TinyLirf lirf(env, cfg);
  CHECK(lirf.initial_task_policy().config().exploration_correlation == 0);
  CHECK(lirf.task_policy().config().exploration_correlation == 0.8);
}

TEST_CASE("fine tuning starts pi T from pi T0 and from scratch does not") {
  for (auto start : {lirf::LirfStart::fine_tune, lirf::LirfStart::from_scratch}) {
    World env;
    auto cfg = tiny_pipeline();
    cfg.start = start;
    cfg.lirf_steps = 0;
    TinyLirf lirf(env, cfg);
    lirf.run();
    const bool same = learned_numbers(lirf.task_policy()) == learned_numbers(lirf.initial_task_policy());
    CHECK(same == (start == lirf::LirfStart::fine_tune));
    CHECK(lirf.task_policy().replay().size() == 0);  // VICE's rewards are not carried over
  }
}

TEST_CASE("learning code never calls success during VICE negatives IRF and LIRF") {
  GuardedWorld env;
  auto cfg = tiny_pipeline(11);
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, TinyProbe> lirf(env, cfg);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(lirf.run());
    lirf::Rng crng(3);
    CHECK_NOTHROW(lirf.calibrate_threshold(crng));
  }
  CHECK(env.base().calls() == 0);
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  // Nor does a stage 4 whose pi_R keeps learning on the task outcomes.
  auto refreshed_cfg = cfg;
  refreshed_cfg.irf_refresh.every = 2;
  refreshed_cfg.irf_refresh.steps = 3;
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, TinyProbe> refreshed(env, refreshed_cfg);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(refreshed.run());
  }
  CHECK(env.base().calls() == 0);
  CHECK(refreshed.refresh_stats().refreshes == 15);
  // A Manual IRF pipeline never reads it either.
  using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, Manual> manual(env, cfg, Manual{Vec<1>(0.7f)});
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(manual.run());
  }
  CHECK(env.base().calls() == 0);
  // The guard does catch ground truth: evaluation and the GT keeper read it.
  lirf::Rng rng(1);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_THROWS_AS(lirf::evaluate(env, lirf.task_policy(), 1, rng), lirf::Error);
  }
  lirf::evaluate(env, lirf.task_policy(), 3, rng);
  CHECK(env.base().calls() == 4);
}

TEST_CASE("IRF refresh keeps the latest outcomes as negatives and trains a copy of pi R on schedule") {
  World env;
  lirf::Rng rng(3);
  TinyProbe pi_r(tiny_sac(), rng);
  const SliderD d;
  const auto p = lirf::draw_positives(env, 4, rng);
  std::vector<MiniDoor::State> n;
  for (int i = 0; i < 3; ++i) {
    env.reset(rng);
    n.push_back(env.state());
  }
  lirf::IrfRefreshConfig cfg;
  cfg.every = 2;
  cfg.steps = 2 * MiniDoor::Probe::horizon;
  cfg.recent = 3;
  lirf::IrfRefresh<World, TinyProbe, SliderD> refresh(pi_r, d, p, n, cfg, rng.split());
  std::vector<MiniDoor::State> outcomes;
  for (int k = 0; k < 5; ++k) {
    env.reset(rng);
    outcomes.push_back(env.state());
    refresh.after_episode(env, outcomes.back());
  }
  CHECK(refresh.stats().outcomes == 5);
  CHECK(refresh.stats().refreshes == 2);         // after outcomes 2 and 4
  CHECK(refresh.stats().probe_episodes == 4);    // two whole probe episodes each
  CHECK(pi_r.steps() == 2 * cfg.steps);
  // The ring holds outcomes 3, 4, 5 (the first two were overwritten in place).
  const std::vector<MiniDoor::State> ring{outcomes[3], outcomes[4], outcomes[2]};
  CHECK(refresh.recent_outcomes() == ring);
  lirf::IrfRefreshConfig bad = cfg;
  bad.steps = 0;
  CHECK(contains(error_text([&] { lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, n, bad, lirf::Rng(1)); }),
                 "steps"));
  CHECK(contains(error_text([&] { lirf::IrfRefresh<World, TinyProbe, SliderD>(pi_r, d, p, {}, cfg, lirf::Rng(1)); }),
                 "negative"));
}

TEST_CASE("a refreshed stage 4 trains a copy of pi R and keeps stage 3's") {
  World env;
  auto cfg = tiny_pipeline(9);
  cfg.irf_refresh.every = 3;
  cfg.irf_refresh.steps = 2 * MiniDoor::Probe::horizon;
  TinyLirf lirf(env, cfg);
  lirf.run_vice();
  lirf.run_negatives();
  lirf.run_irf();
  const auto stage3 = learned_numbers(lirf.probe_policy());
  lirf.run_lirf();
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.refresh_stats().outcomes == 30);
  CHECK(lirf.refresh_stats().refreshes == 10);
  CHECK(lirf.refresh_stats().probe_episodes == 20);
  CHECK(learned_numbers(lirf.stage3_probe_policy()) == stage3);
  CHECK(learned_numbers(lirf.probe_policy()) != stage3);
  CHECK(lirf.probe_policy().steps() == 10 * cfg.irf_refresh.steps);  // its own counter: a fresh replay
  // Like any new SAC learner, the copy first takes the probe config's 50 uniform-random steps
  // (warm_up, the default) and then updates after every stored transition; without warm_up it
  // learns from its first step.
  CHECK(lirf.probe_policy().stats().updates == 10 * cfg.irf_refresh.steps - cfg.probe.learning_starts);
  {
    World env3;
    auto cold = cfg;
    cold.irf_refresh.warm_up = false;
    TinyLirf no_warm_up(env3, cold);
    no_warm_up.run();
    CHECK(no_warm_up.probe_policy().stats().updates == 10 * cfg.irf_refresh.steps);
    CHECK(learned_numbers(no_warm_up.probe_policy()) != learned_numbers(lirf.probe_policy()));
  }
  // Without refresh, probe_policy() stays stage 3's.
  World env2;
  TinyLirf fixed(env2, tiny_pipeline(9));
  fixed.run();
  CHECK(learned_numbers(fixed.probe_policy()) == stage3);
  CHECK(fixed.refresh_stats().refreshes == 0);
  // A fixed (scripted) probe cannot be refreshed.
  using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;
  CHECK(contains(error_text([&] { lirf::LirfPipeline<World, TinyTask, TinyVice, Manual>(env, cfg, Manual{Vec<1>(0.7f)}); }),
                 "irf_refresh needs a learned probe"));
}

TEST_CASE("same seed gives a bit identical pipeline and another seed does not") {
  auto run = [](std::uint64_t seed) {
    World env;
    auto lirf = std::make_unique<TinyLirf>(env, tiny_pipeline(seed));
    lirf->run();
    return std::make_tuple(learned_numbers(lirf->task_policy()), learned_numbers(lirf->probe_policy()),
                           learned_numbers(lirf->vice().classifier()), lirf->negatives());
  };
  const auto a = run(21), b = run(21), c = run(22);
  CHECK(std::get<0>(a) == std::get<0>(b));
  CHECK(std::get<1>(a) == std::get<1>(b));
  CHECK(std::get<2>(a) == std::get<2>(b));
  CHECK(std::get<3>(a) == std::get<3>(b));
  CHECK(std::get<0>(a) != std::get<0>(c));
}

TEST_CASE("a pipeline resumed from any stage checkpoint matches an uninterrupted run") {
  TempDir dir("reward_resume");
  World env;
  TinyLirf full(env, tiny_pipeline(5));
  full.run();
  for (auto stop : {lirf::Stage::vice, lirf::Stage::negatives, lirf::Stage::irf}) {
    const auto path = dir.path / (std::string(lirf::stage_name(stop)) + ".ckpt");
    {
      World env1;
      TinyLirf first(env1, tiny_pipeline(5));
      while (first.stages_done() != stop) {
        switch (first.stages_done()) {
          case lirf::Stage::none: first.run_vice(); break;
          case lirf::Stage::vice: first.run_negatives(); break;
          default: first.run_irf(); break;
        }
      }
      first.save(path);
    }
    World env2;
    TinyLirf second(env2, tiny_pipeline(5));
    second.load(path);
    CHECK(second.stages_done() == stop);
    second.run(dir.path / "after.ckpt");
    CHECK(learned_numbers(second.task_policy()) == learned_numbers(full.task_policy()));
    CHECK(learned_numbers(second.probe_policy()) == learned_numbers(full.probe_policy()));
    CHECK(second.positives() == full.positives());
    CHECK(second.negatives() == full.negatives());
    CHECK(second.irf_report().positive_episodes == full.irf_report().positive_episodes);
  }
  // With a refreshing stage 4 too: the refreshed pi_R starts from stage 3's networks alone.
  {
    auto rcfg = tiny_pipeline(5);
    rcfg.irf_refresh.every = 2;
    rcfg.irf_refresh.steps = 3;
    World env4;
    TinyLirf whole(env4, rcfg);
    whole.run(dir.path / "refreshed.ckpt");
    World env5;
    TinyLirf again(env5, rcfg);
    again.load(dir.path / "irf.ckpt");
    again.run();
    CHECK(learned_numbers(again.task_policy()) == learned_numbers(whole.task_policy()));
    CHECK(learned_numbers(again.probe_policy()) == learned_numbers(whole.probe_policy()));
    CHECK(again.refresh_stats().probe_episodes == whole.refresh_stats().probe_episodes);
    World env6;
    TinyLirf reloaded(env6, rcfg);
    reloaded.load(dir.path / "refreshed.ckpt");
    CHECK(learned_numbers(reloaded.probe_policy()) == learned_numbers(whole.probe_policy()));
    CHECK(learned_numbers(reloaded.stage3_probe_policy()) == learned_numbers(whole.stage3_probe_policy()));
    CHECK(reloaded.refresh_stats().refreshes == whole.refresh_stats().refreshes);
  }
  // load(path, last) restores no stage after `last`: stage 4 runs again, here as before.
  {
    World env7;
    TinyLirf redo(env7, tiny_pipeline(5));
    redo.load(dir.path / "after.ckpt", lirf::Stage::irf);
    CHECK(redo.stages_done() == lirf::Stage::irf);
    CHECK(redo.task_reward_stats().episodes == 0);
    redo.run();
    CHECK(learned_numbers(redo.task_policy()) == learned_numbers(full.task_policy()));
    World env8;
    TinyLirf early(env8, tiny_pipeline(5));
    early.load(dir.path / "after.ckpt", lirf::Stage::vice);
    CHECK(early.stages_done() == lirf::Stage::vice);
    CHECK(early.negatives().empty());
  }
  // The final checkpoint restores everything, and a finished pipeline has nothing left to run.
  World env3;
  TinyLirf done(env3, tiny_pipeline(5));
  done.load(dir.path / "after.ckpt");
  CHECK(done.stages_done() == lirf::Stage::lirf);
  CHECK(learned_numbers(done.task_policy()) == learned_numbers(full.task_policy()));
  CHECK(learned_numbers(done.initial_task_policy()) == learned_numbers(full.initial_task_policy()));
  CHECK(done.task_reward_stats().mean_d_star == full.task_reward_stats().mean_d_star);
  done.run();
  CHECK(learned_numbers(done.task_policy()) == learned_numbers(full.task_policy()));
}

// ---- any learner that meets the concepts ------------------------------------------------------

namespace {

// A deliberately simple non-SAC learner: a linear policy tanh(W o + b), Gaussian exploration,
// and a trivial update (the bias steps along the last explored action, weighted by its reward).
// It need not learn the door: it shows the pipeline composes with an agent of its own Config.
struct LinearConfig {
  double step_size = 0.01;
  double noise = 0.3;
  void validate() const {
    lirf::require(step_size > 0 && std::isfinite(step_size), "LinearConfig", "step_size must be positive", step_size);
    lirf::require(noise >= 0 && std::isfinite(noise), "LinearConfig", "noise must be >= 0", noise);
  }
};

template <int O, int A>
class LinearAgent {
 public:
  using Config = LinearConfig;
  using Observation = Vec<O>;
  using Action = Vec<A>;

  LinearAgent(const Config& cfg, lirf::Rng& rng) : cfg_((cfg.validate(), cfg)), w_(lirf::Vector::Zero(A * (O + 1))) {
    for (Eigen::Index i = 0; i < w_.size(); ++i) w_[i] = static_cast<Scalar>(0.1 * rng.normal());
  }
  Action act(const Observation& o, lirf::Rng&, bool) const {
    const Eigen::Map<const lirf::Mat<A, O>> w(w_.data());
    const Eigen::Map<const Vec<A>> b(w_.data() + A * O);
    return (w * o + b).array().tanh().matrix();
  }
  Action collect_action(const Observation& o, lirf::Rng& rng) {
    Action a = act(o, rng, false);
    for (int i = 0; i < A; ++i)
      a[i] = std::clamp(a[i] + static_cast<Scalar>(cfg_.noise * rng.normal()), Scalar(-1), Scalar(1));
    return a;
  }
  void observe(const Observation&, const Action& a, Scalar r, const Observation&, bool) {
    last_action_ = a;
    last_reward_ = r;
  }
  void train_step(lirf::Rng&) {
    Eigen::Map<Vec<A>> b(w_.data() + A * O);
    b += static_cast<Scalar>(cfg_.step_size) * last_reward_ * last_action_;
    b = b.cwiseMax(Scalar(-3)).cwiseMin(Scalar(3));
    ++steps_;
  }
  long steps() const { return steps_; }

  template <class V>
  void visit_state(V&& v) {
    v("w", w_);
  }
  template <class V>
  void visit_optimisers(V&&) {}  // none: the update has no state of its own

 private:
  LinearConfig cfg_;
  lirf::Vector w_;
  Action last_action_ = Action::Zero();
  Scalar last_reward_ = 0;
  long steps_ = 0;
};

using LinearTask = LinearAgent<12, 2>;
using LinearProbe = LinearAgent<4, 1>;
using LinearLirf = lirf::LirfPipeline<World, LinearTask, TinyVice, LinearProbe>;
static_assert(lirf::PipelineAgentFor<LinearTask, World> && lirf::PipelineAgentFor<LinearProbe, lirf::ProbeOf<World>>);
static_assert(!lirf::WarmUpConfig<LinearConfig> && lirf::WarmUpConfig<lirf::SacConfig>);
static_assert(std::same_as<LinearLirf::Config, lirf::BasicLirfPipelineConfig<LinearConfig, LinearConfig>>);
static_assert(std::same_as<TinyLirf::Config, lirf::LirfPipelineConfig>);

LinearLirf::Config linear_pipeline() {
  LinearLirf::Config c;
  c.seed = 3;
  c.positives = 12;
  c.negatives = 6;
  c.vice_steps = 240;
  c.irf_steps = 120;
  c.lirf_steps = 240;
  c.vice.classifier.batch_size = 32;
  c.vice.train_every = 4;
  c.irf_refresh.every = 10;  // a learning critic of the agent's own kind
  c.irf_refresh.steps = 30;
  return c;
}

}  // namespace

TEST_CASE("a pipeline of non-SAC agents composes runs every stage and saves and loads") {
  TempDir dir("reward_linear");
  const auto path = dir.path / "linear.ckpt";
  World env;
  LinearLirf lirf(env, linear_pipeline());
  lirf.run(path);
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  CHECK(lirf.initial_task_policy().steps() == 240);
  CHECK(lirf.stage3_probe_policy().steps() == 120);
  CHECK(lirf.task_policy().steps() == 240);
  CHECK(lirf.negatives().size() == 6);
  CHECK(lirf.irf_report().episodes == 40);
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.refresh_stats().refreshes == 3);
  CHECK(lirf.probe_policy().steps() == 3 * 30);  // the refreshed copy learned on its own

  World env2;
  LinearLirf again(env2, linear_pipeline());
  again.load(path);
  CHECK(again.stages_done() == lirf::Stage::lirf);
  CHECK(learned_numbers(again.task_policy()) == learned_numbers(lirf.task_policy()));
  CHECK(learned_numbers(again.initial_task_policy()) == learned_numbers(lirf.initial_task_policy()));
  CHECK(learned_numbers(again.stage3_probe_policy()) == learned_numbers(lirf.stage3_probe_policy()));
  CHECK(learned_numbers(again.probe_policy()) == learned_numbers(lirf.probe_policy()));
  CHECK(again.positives() == lirf.positives());
  CHECK(again.task_reward_stats().mean_d_star == lirf.task_reward_stats().mean_d_star);
  CHECK(again.statistics() == lirf.statistics());

  // Stage 4 again from the loaded stage 3 gives the same pi_T as the unbroken run.
  World env3;
  LinearLirf redo(env3, linear_pipeline());
  redo.load(path, lirf::Stage::irf);
  redo.run();
  CHECK(learned_numbers(redo.task_policy()) == learned_numbers(lirf.task_policy()));

  // Skipping the warm-up needs a Config that has one.
  auto no_warm_up = linear_pipeline();
  no_warm_up.irf_refresh.warm_up = false;
  CHECK(contains(error_text([&] { LinearLirf(env, no_warm_up); }), "warm-up"));
}

TEST_CASE("pipeline statistics list the stage results that save and load write") {
  World env;
  TinyLirf lirf(env, tiny_pipeline());
  CHECK(lirf.statistics().empty());
  lirf.run_vice();
  lirf.run_negatives();
  lirf.run_irf();
  const auto stats = lirf.statistics();
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : stats)
      if (k == key) return v;
    FAIL("no statistic " << key);
    return -1.0;
  };
  CHECK(value("classifier/updates") == 60);
  CHECK(value("P") == 12);
  CHECK(value("N") == 6);
  CHECK(value("irf/episodes") == 40);
  CHECK(value("irf/positive_episodes") == 20);
  for (const auto& [k, v] : stats) CHECK_MESSAGE(k.rfind("lirf/", 0) != 0, k);  // stage 4 not done
}
