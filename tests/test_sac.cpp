// Eigen's own heap allocations bypass operator new (it calls malloc), so the no-allocation test
// also forbids them through Eigen's runtime switch; its assertion throws here, in every build type.
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  do {                  \
    if (!(x)) throw std::logic_error("Eigen assertion failed: " #x); \
  } while (false)

#include <doctest/doctest.h>

#include <unistd.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include "lirf/envs/pendulum.hpp"
#include "lirf/io/config_record.hpp"
#include "lirf/rl/evaluate.hpp"
#include "lirf/rl/loop.hpp"
#include "lirf/rl/sac.hpp"
#include "support/allocation_counter.hpp"
#include "support/error_text.hpp"
#include "support/small_sac.hpp"

namespace {

using G = lirf::SquashedGaussian<2>;

// log pi(a) written out directly in double: log N(u; mu, sigma) - sum log(1 - tanh(u)^2).
double reference_log_prob(const lirf::Matrix& head, const lirf::Matrix& eps, int j) {
  double lp = 0;
  for (int i = 0; i < 2; ++i) {
    const double mu = head(i, j), log_std = std::clamp<double>(head(2 + i, j), -20, 2);
    const double u = mu + std::exp(log_std) * eps(i, j);
    const double z = (u - mu) / std::exp(log_std);
    lp += -0.5 * z * z - log_std - 0.5 * std::log(2 * M_PI) - std::log(1 - std::tanh(u) * std::tanh(u));
  }
  return lp;
}

using lirf_test::PinkSac;
using lirf_test::RedSac;
using lirf_test::SmallSac;
using lirf_test::small_config;

}  // namespace

TEST_CASE("squashed Gaussian log-prob matches the change-of-variables formula") {
  lirf::Rng rng(2);
  lirf::Matrix head(4, 6);
  head << 0.1f, -0.5f, 1.5f, 0.0f, -2.0f, 0.7f,
          0.3f, 0.2f, -1.0f, 2.5f, 0.4f, -0.1f,
          -0.5f, 0.0f, -1.0f, 0.5f, 2.2f, -25.0f,  // the last two columns exercise the clamp
          0.2f, -2.0f, 0.1f, -0.3f, 1.0f, -1.0f;
  lirf::Matrix eps(2, 6);
  for (int j = 0; j < 6; ++j) for (int i = 0; i < 2; ++i) eps(i, j) = float(rng.normal());
  eps(0, 4) = 0.6f;  // keep u moderate where sigma is large, so the double reference is exact
  G g;
  g.sample_with(head, eps);
  for (int j = 0; j < 6; ++j) {
    CHECK(std::abs(g.action()(0, j)) <= 1.0f);
    CHECK(g.log_prob()(0, j) == doctest::Approx(reference_log_prob(head, eps, j)).epsilon(1e-4));
  }
  // Saturated actions keep a finite log-prob (the stable form of the correction).
  lirf::Matrix far = head;
  far(0, 0) = 40.0f;
  g.sample_with(far, eps);
  CHECK(std::isfinite(g.log_prob()(0, 0)));
  g.sample(head, rng);
  CHECK(g.log_prob().allFinite());
}

TEST_CASE("one-dimensional squashed Gaussian log-prob is accurate into saturation") {
  // The A = 1 case takes its own (unreduced) path; u runs to +-9, where 1 - tanh^2 ~ 6e-8.
  const int n = 181;
  lirf::Matrix head(2, n), eps(1, n);
  lirf::Rng rng(5);
  for (int j = 0; j < n; ++j) {
    head(0, j) = -9.0f + 0.1f * float(j);
    head(1, j) = float(rng.uniform(-3, 1));
    eps(0, j) = float(0.3 * rng.normal());
  }
  lirf::SquashedGaussian<1> g;
  g.sample_with(head, eps);
  for (int j = 0; j < n; ++j) {
    const double log_std = head(1, j), u = head(0, j) + std::exp(log_std) * double(eps(0, j));
    const double t = std::tanh(u);
    const double ref = -0.5 * double(eps(0, j)) * eps(0, j) - log_std - 0.5 * std::log(2 * M_PI) - std::log(1 - t * t);
    CHECK_MESSAGE(std::abs(g.log_prob()(0, j) - ref) <= 1e-4 + 1e-5 * std::abs(ref), "column " << j << " u " << u);
  }
}

TEST_CASE("squashed Gaussian backward matches finite differences") {
  lirf::Rng rng(9);
  lirf::Matrix head = lirf::Matrix::Random(4, 5);
  head.bottomRows(2) *= 0.5f;
  lirf::Matrix eps(2, 5);
  for (int j = 0; j < 5; ++j) for (int i = 0; i < 2; ++i) eps(i, j) = float(rng.normal());
  const lirf::Matrix ca = lirf::Matrix::Random(2, 5), cl = lirf::Matrix::Random(1, 5);
  auto loss = [&](const lirf::Matrix& hd) {
    G g;
    g.sample_with(hd, eps);
    return (g.action().cast<double>().array() * ca.cast<double>().array()).sum() +
           (g.log_prob().cast<double>().array() * cl.cast<double>().array()).sum();
  };
  G g;
  g.sample_with(head, eps);
  lirf::Matrix d_head;
  g.backward(ca, cl, d_head);
  const float h = 1e-3f;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 4; ++i) {
      lirf::Matrix p = head, m = head;
      p(i, j) += h;
      m(i, j) -= h;
      const double fd = (loss(p) - loss(m)) / (2.0 * h);
      CHECK_MESSAGE(std::abs(fd - d_head(i, j)) <= 3e-3 + 1e-2 * std::abs(fd), "entry " << i << "," << j);
    }
}

TEST_CASE("SacConfig rejects out-of-range and non-finite values naming the field") {
  auto rejects = [](auto mutate, const char* field) {
    lirf::SacConfig c;
    mutate(c);
    try {
      c.validate();
      FAIL("accepted a bad " << field);
    } catch (const lirf::Error& e) {
      CHECK_MESSAGE(std::string(e.what()).find(field) != std::string::npos, e.what());
    }
  };
  rejects([](auto& c) { c.actor_lr = std::nan(""); }, "actor_lr");
  rejects([](auto& c) { c.critic_lr = -1; }, "critic_lr");
  rejects([](auto& c) { c.batch_size = 0; }, "batch_size");
  rejects([](auto& c) { c.gamma = 1.5; }, "gamma");
  rejects([](auto& c) { c.tau = 0; }, "tau");
  rejects([](auto& c) { c.buffer_size = -5; }, "buffer_size");
  rejects([](auto& c) { c.init_alpha = INFINITY; }, "init_alpha");
  rejects([](auto& c) { c.train_freq = 0; }, "train_freq");
  rejects([](auto& c) { c.threads = 3; }, "threads");
  rejects([](auto& c) { c.threads = 0; }, "threads");
  lirf::SacConfig ok;
  CHECK_NOTHROW(ok.validate());
  CHECK(ok.actor_lr == 3e-4);
  CHECK(ok.batch_size == 256);
  CHECK(ok.gamma == 0.99);
  CHECK(ok.tau == 0.005);
  CHECK(ok.buffer_size == 1'000'000);
  CHECK(ok.threads == 1);
  lirf::Rng rng(1);
  lirf::SacConfig bad;
  bad.batch_size = -1;
  CHECK_THROWS_AS((SmallSac(bad, rng)), lirf::Error);
  // The noise's parameters are validated with the rest, before the agent is built.
  lirf::BasicSacConfig<lirf::Ar1NoiseConfig> red;
  red.noise.beta = 1;
  CHECK_THROWS_WITH_AS(red.validate(), "Ar1NoiseConfig: beta must be in [0, 1) (got 1)", lirf::Error);
  CHECK_THROWS_WITH_AS((RedSac(red, rng)), doctest::Contains("beta"), lirf::Error);
  lirf::BasicSacConfig<lirf::PinkLikeNoiseConfig> pink;
  pink.noise.octaves = 0;
  CHECK_THROWS_WITH_AS(pink.validate(), doctest::Contains("octaves must be in [1, 16] (got 0)"), lirf::Error);
}

TEST_CASE("with_noise keeps every SAC setting and takes the noise's parameters") {
  lirf::SacConfig white = small_config();
  white.threads = 2;
  white.target_entropy = -0.5;
  const auto red = white.with_noise(lirf::Ar1NoiseConfig{.beta = 0.3});
  static_assert(std::same_as<std::remove_const_t<decltype(red)>, RedSac::Config>);
  CHECK(red.noise.beta == 0.3);
  CHECK(red.threads == 2);  // not in the record: same_results
  lirf::ConfigRecord a, b;
  a.add_value("sac", white);
  b.add_value("sac", red);
  REQUIRE(b.lines().size() == a.lines().size() + 1);
  std::vector<lirf::ConfigRecord::Line> kept;
  for (const auto& l : b.lines())
    if (l.key != "sac.noise.beta") kept.push_back(l);
  CHECK(kept == a.lines());
  CHECK(*b.find("sac.noise.beta") == "0.3");
  CHECK(*b.find("sac.target_entropy") == "-0.5");
}

TEST_CASE("Sac reports a non-finite reward with the step number") {
  lirf::Rng rng(1);
  SmallSac sac(small_config(), rng);
  CHECK_THROWS_WITH_AS(sac.observe({1, 0, 0}, lirf::Vec<1>(0), NAN, {1, 0, 0}, false),
                       doctest::Contains("step 0"), lirf::Error);
}

TEST_CASE("Sac update does not allocate once its buffers exist") {
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    lirf::Rng rng(4);
    lirf::SacConfig cfg;  // paper scale: 3 x 128, batch 256
    cfg.buffer_size = 2000;
    cfg.threads = threads;
    lirf::Sac<8, 2> sac(cfg, rng);
    for (int i = 0; i < 600; ++i) {
      lirf::Vec<8> o = lirf::Vec<8>::Random();
      sac.observe(o, lirf::Vec<2>::Random(), 0.5f, o, i % 50 == 0);
    }
    sac.update(rng);  // sizes every buffer
    Eigen::internal::set_is_malloc_allowed(false);
    CHECK_THROWS_AS(lirf::Matrix(64, 64), std::logic_error);  // the switch is live
    const long before = heap_allocations();
    bool eigen_allocated = false;
    try {
      for (int i = 0; i < 5; ++i) sac.update(rng);
    } catch (const std::logic_error&) {
      eigen_allocated = true;
    }
    const long during = heap_allocations() - before;
    Eigen::internal::set_is_malloc_allowed(true);
    CHECK_FALSE(eigen_allocated);
    { std::vector<int> probe(100); CHECK(heap_allocations() > before); }  // the counter is live
    CHECK(during == 0);
    CHECK(sac.stats().updates == 6);
  }
}

TEST_CASE("Sac terminal transitions do not bootstrap") {
  // One state, reward 1, gamma 0.5: a terminal transition's fixed point is Q = 1, a
  // non-terminal one's is Q = 1 / (1 - gamma) - alpha-terms; with alpha fixed tiny, Q = 2.
  for (bool terminal : {true, false}) {
    lirf::Rng rng(3);
    lirf::SacConfig c = small_config();
    c.gamma = 0.5;
    c.auto_alpha = false;
    c.init_alpha = 1e-6;
    c.tau = 0.05;
    c.critic_lr = 3e-3;
    SmallSac sac(c, rng);
    const lirf::Vec<3> o(1, 0, 0);
    for (int i = 0; i < 200; ++i) sac.observe(o, lirf::Vec<1>(float(rng.uniform(-1, 1))), 1.0f, o, terminal);
    for (int i = 0; i < 1500; ++i) sac.update(rng);
    lirf::Matrix x(4, 1);
    x << 1, 0, 0, 0.3f;
    typename SmallSac::CriticNet::Cache cache;
    const float q = sac.critic(0).forward(x, cache)(0, 0);
    CHECK(q == doctest::Approx(terminal ? 1.0 : 2.0).epsilon(0.05));
  }
}

TEST_CASE("two SAC runs with the same seed give bit-identical parameters") {
  auto run = [] {
    lirf::Rng rng(77);
    lirf::Pendulum env;
    SmallSac sac(small_config(), rng);
    lirf::EnvReward reward;
    lirf::train(env, sac, reward, 600, rng);
    return sac;
  };
  auto a = run(), b = run();
  CHECK(a.stats().updates == 500);
  CHECK(a.actor().params() == b.actor().params());
  CHECK(a.critic(0).params() == b.critic(0).params());
  CHECK(a.target_critic(1).params() == b.target_critic(1).params());
  CHECK(a.alpha() == b.alpha());
  lirf::Rng other(78);
  lirf::Pendulum env;
  SmallSac c(small_config(), other);
  CHECK(c.actor().params() != a.actor().params());
}

// Actions collect_action draws for one fixed observation, 400 episodes of 50 steps, by a Sac
// with exploration noise Noise: their spread, and their correlation at a lag within an episode
// and across an episode's end.
struct NoiseStats { double mean = 0, var = 0, lag1 = 0, lag10 = 0, across = 0; };
template <class Agent> NoiseStats exploration_stats(const typename Agent::Config& noise_config) {
  lirf::Rng rng(11);
  typename Agent::Config c = noise_config;
  c.learning_starts = 0;
  Agent sac(c, rng);
  const lirf::Vec<3> o(0.3f, -0.2f, 0.5f);
  const int episodes = 400, length = 50;
  std::vector<double> a(episodes * length);
  for (int e = 0; e < episodes; ++e) {
    sac.begin_episode();
    for (int t = 0; t < length; ++t) a[e * length + t] = sac.collect_action(o, rng)[0];
  }
  NoiseStats s;
  for (double x : a) s.mean += x / a.size();
  for (double x : a) s.var += (x - s.mean) * (x - s.mean) / a.size();
  auto within = [&](int lag) {
    double sum = 0;
    int n = 0;
    for (int e = 0; e < episodes; ++e)
      for (int t = 0; t + lag < length; ++t, ++n) sum += (a[e * length + t] - s.mean) * (a[e * length + t + lag] - s.mean);
    return sum / n / s.var;
  };
  double sum = 0;  // an episode's last action against the next episode's first
  for (int e = 0; e < episodes; ++e)
    sum += (a[e * length + length - 1] - s.mean) * (a[((e + 1) % episodes) * length] - s.mean);
  s.lag1 = within(1);
  s.lag10 = within(10);
  s.across = sum / episodes / s.var;
  return s;
}

TEST_CASE("Sac with AR(1) noise keeps each action's distribution, makes successive ones lean alike, and restarts") {
  // With white noise consecutive samples are independent; with AR(1) noise of beta = 0.9 they
  // are strongly correlated within an episode, not across episodes (begin_episode restarts the
  // noise), and spread as much as independent ones.
  const NoiseStats plain = exploration_stats<SmallSac>(small_config());
  const NoiseStats red = exploration_stats<RedSac>(small_config(lirf::Ar1NoiseConfig{.beta = 0.9}));
  MESSAGE("white: var " << plain.var << " lag-1 " << plain.lag1 << "; beta 0.9: var " << red.var << " lag-1 "
                        << red.lag1 << " across episodes " << red.across);
  CHECK(std::abs(plain.lag1) < 0.05);
  CHECK(red.lag1 > 0.8);
  CHECK(std::abs(red.across) < 0.15);
  CHECK(red.var == doctest::Approx(plain.var).epsilon(0.15));
  CHECK(red.mean == doctest::Approx(plain.mean).epsilon(0.1).scale(std::sqrt(plain.var)));
}

TEST_CASE("Sac with pink-like noise correlates its actions over many time scales") {
  // Six octaves: see test_exploration_noise.cpp for the noise itself; through the policy's tanh
  // the actions keep most of it.
  const NoiseStats plain = exploration_stats<SmallSac>(small_config());
  const NoiseStats pink = exploration_stats<PinkSac>(small_config(lirf::PinkLikeNoiseConfig{.octaves = 6}));
  MESSAGE("pink, 6 octaves: var " << pink.var << " (white " << plain.var << ") lag-1 " << pink.lag1 << " lag-10 "
                                  << pink.lag10 << " across episodes " << pink.across);
  CHECK(pink.lag1 > 0.55);
  CHECK(pink.lag1 < 0.8);
  CHECK(pink.lag10 > 0.15);
  CHECK(pink.lag10 < 0.4);
  CHECK(std::abs(pink.across) < 0.15);
  CHECK(std::abs(plain.lag10) < 0.05);
  CHECK(pink.var == doctest::Approx(plain.var).epsilon(0.15));
}

TEST_CASE("Sac's begin_episode restarts its noise: an episode's first action does not lean on the last") {
  // Two agents built alike; one has collected an episode with AR(1) noise. After begin_episode
  // its next action is the fresh agent's, draw for draw; without it, it leans on the past.
  auto config = small_config(lirf::Ar1NoiseConfig{.beta = 0.95});
  config.learning_starts = 0;
  lirf::Rng i1(5), i2(5), i3(5);
  RedSac used(config, i1), fresh(config, i2), unrestarted(config, i3);
  const lirf::Vec<3> o(0.1f, 0.7f, -0.4f);
  lirf::Rng past(3);
  for (int t = 0; t < 30; ++t) {
    used.collect_action(o, past);
    unrestarted.collect_action(o, past);
  }
  used.begin_episode();
  fresh.begin_episode();
  lirf::Rng r1(9), r2(9), r3(9);
  const lirf::Vec<1> first = fresh.collect_action(o, r2);
  CHECK(used.collect_action(o, r1) == first);
  CHECK(unrestarted.collect_action(o, r3) != first);
  for (int t = 0; t < 5; ++t) CHECK(used.collect_action(o, r1) == fresh.collect_action(o, r2));
}

TEST_CASE("with white noise collect_action draws exactly what act draws, as do AR(1) with beta 0 and one octave") {
  lirf::Rng init(5);
  lirf::SacConfig c = small_config();
  c.learning_starts = 0;
  SmallSac sac(c, init);
  lirf::Rng r1(9), r2(9);
  const lirf::Vec<3> o(0.1f, 0.7f, -0.4f);
  for (int i = 0; i < 20; ++i) CHECK(sac.collect_action(o, r1) == sac.act(o, r2, false));
  // The degenerate correlated noises are white noise, action for action.
  auto red_config = small_config(lirf::Ar1NoiseConfig{.beta = 0});
  auto pink_config = small_config(lirf::PinkLikeNoiseConfig{.octaves = 1});
  red_config.learning_starts = pink_config.learning_starts = 0;
  lirf::Rng i1(5), i2(5), i3(5);
  SmallSac white(c, i1);
  RedSac red(red_config, i2);
  PinkSac pink(pink_config, i3);
  lirf::Rng w(9), a(9), b(9);
  for (int i = 0; i < 20; ++i) {
    if (i == 10) {
      white.begin_episode();
      red.begin_episode();
      pink.begin_episode();
    }
    const lirf::Vec<1> expected = white.collect_action(o, w);
    CHECK(red.collect_action(o, a) == expected);
    CHECK(pink.collect_action(o, b) == expected);
  }
}

TEST_CASE("collect_action allocates nothing once it has run, with every noise") {
  auto no_allocation = [](auto& sac) {
    const lirf::Vec<3> o(0.1f, 0.7f, -0.4f);
    lirf::Rng rng(2);
    sac.collect_action(o, rng);  // sizes the actor's cache
    Eigen::internal::set_is_malloc_allowed(false);
    const long before = heap_allocations();
    bool eigen_allocated = false;
    try {
      for (int t = 0; t < 50; ++t) {
        if (t % 10 == 0) sac.begin_episode();
        sac.collect_action(o, rng);
      }
    } catch (const std::logic_error&) {
      eigen_allocated = true;
    }
    const long during = heap_allocations() - before;
    Eigen::internal::set_is_malloc_allowed(true);
    CHECK_FALSE(eigen_allocated);
    CHECK(during == 0);
  };
  lirf::SacConfig c = small_config();
  c.learning_starts = 0;
  auto red_config = small_config(lirf::Ar1NoiseConfig{});
  auto pink_config = small_config(lirf::PinkLikeNoiseConfig{.octaves = 16});
  red_config.learning_starts = pink_config.learning_starts = 0;
  lirf::Rng rng(1);
  SmallSac white(c, rng);
  RedSac red(red_config, rng);
  PinkSac pink(pink_config, rng);
  no_allocation(white);
  no_allocation(red);
  no_allocation(pink);
}

TEST_CASE("the training loop starts each episode of the agent") {
  struct Counting : SmallSac {
    using SmallSac::SmallSac;
    int begun = 0;
    void begin_episode() { ++begun; SmallSac::begin_episode(); }
  };
  lirf::Rng rng(2);
  lirf::Pendulum env;
  Counting sac(small_config(), rng);
  lirf::EnvReward reward;
  lirf::train(env, sac, reward, 3 * lirf::Pendulum::horizon, rng);
  CHECK(sac.begun == 4);  // the first episode, and one after each of the three that ended
}

TEST_CASE("evaluate's end-of-episode callback sees each episode where the policy left the world") {
  // A Pendulum that ends its episodes terminal after 5 steps and counts the steps since reset:
  // the callback must come after each episode's last step and before the next reset, count a
  // terminal episode's steps, and change nothing evaluate reports or draws.
  struct Short : lirf::Pendulum {
    int since_reset = -1;
    Observation reset(lirf::Rng& rng) { since_reset = 0; return Pendulum::reset(rng); }
    lirf::Step<Observation> step(const Action& a) {
      auto s = Pendulum::step(a);
      s.terminal = ++since_reset == 5;
      return s;
    }
  };
  lirf::Rng init(4);
  SmallSac sac(small_config(), init);
  Short env;
  lirf::Rng r1(21), r2(21);
  std::vector<lirf::EvaluationEpisode> seen;
  std::vector<int> steps_in_world;
  const auto with = lirf::evaluate(env, sac, 4, r1, false, [&](const Short& w, const lirf::EvaluationEpisode& e) {
    seen.push_back(e);
    steps_in_world.push_back(w.since_reset);
  });
  const auto without = lirf::evaluate(env, sac, 4, r2, false);
  REQUIRE(seen.size() == 4);
  CHECK(with.returns == without.returns);
  CHECK(with.mean_return == without.mean_return);
  CHECK(r1.bits() == r2.bits());  // the callback drew nothing
  for (std::size_t e = 0; e < 4; ++e) {
    CHECK(seen[e].index == static_cast<int>(e));
    CHECK(seen[e].steps == 5);
    CHECK(steps_in_world[e] == 5);  // 0 had it come after the next reset
    CHECK(seen[e].ret == with.returns[e]);
  }
}

TEST_CASE("a two-thread SAC update gives bit-identical parameters to a one-thread one") {
  // At the paper's scale, on the same stored transitions and seed.
  auto run = [](int threads) {
    lirf::Rng rng(21);
    lirf::SacConfig cfg;
    cfg.buffer_size = 3000;
    cfg.threads = threads;
    lirf::Sac<8, 2> sac(cfg, rng);
    for (int i = 0; i < 1000; ++i) {
      const lirf::Vec<8> o = lirf::Vec<8>::Constant(float(rng.uniform(-1, 1))), o2 = lirf::Vec<8>::Constant(float(rng.uniform(-1, 1)));
      sac.observe(o, lirf::Vec<2>(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))), float(rng.normal()), o2,
                  i % 50 == 49);
    }
    for (int i = 0; i < 60; ++i) sac.update(rng);
    return sac;
  };
  const auto one = run(1), two = run(2);
  CHECK(two.stats().updates == 60);
  CHECK(one.actor().params() == two.actor().params());
  CHECK(one.critic(0).params() == two.critic(0).params());
  CHECK(one.critic(1).params() == two.critic(1).params());
  CHECK(one.target_critic(0).params() == two.target_critic(0).params());
  CHECK(one.alpha() == two.alpha());
  CHECK(one.stats().critic_loss == two.stats().critic_loss);
  CHECK(one.stats().actor_loss == two.stats().actor_loss);
}

TEST_CASE("a copied two-thread SAC trains on its own") {
  // A copy gets its own worker: both keep training, each as an uncopied one would.
  lirf::Rng rng(8);
  lirf::SacConfig c = small_config();
  c.threads = 2;
  lirf::Pendulum env;
  SmallSac a(c, rng);
  lirf::EnvReward reward;
  lirf::train(env, a, reward, 300, rng);
  SmallSac b = a;
  lirf::Rng ra(1), rb(1);
  for (int i = 0; i < 20; ++i) {
    a.update(ra);
    b.update(rb);
  }
  CHECK(a.stats().updates == b.stats().updates);
  CHECK(a.actor().params() == b.actor().params());
}

// Sizes and values Sac must refuse with a clear lirf::Error rather than die on later: buffers
// and batches no machine can hold, and transitions that would poison the replay buffer.
namespace bounds {

using SmallSac = lirf::Sac<3, 1, lirf::Mlp<3, 16, 2>, lirf::Mlp<4, 16, 1>>;
using WideSac = lirf::Sac<512, 8, lirf::Mlp<512, 8, 16>, lirf::Mlp<520, 8, 1>>;

lirf::SacConfig small_config() {
  lirf::SacConfig c;
  c.batch_size = 8;
  c.buffer_size = 1000;
  return c;
}

std::uint64_t physical_memory() {
  return static_cast<std::uint64_t>(::sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(::sysconf(_SC_PAGE_SIZE));
}

}  // namespace bounds

// buffer_size 2^40 and batch_size INT_MAX passed validate() and died as std::bad_alloc.
TEST_CASE("SacConfig refuses buffer and batch sizes no machine can hold naming the field") {
  lirf::Rng rng(1);
  lirf::SacConfig c = bounds::small_config();
  c.buffer_size = 1L << 40;
  const std::string msg = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(msg, "SacConfig: buffer_size"), msg);
  CHECK(contains(msg, "physical memory"));
  CHECK(contains(msg, "(got 1099511627776)"));
  CHECK_THROWS_AS(bounds::SmallSac(c, rng), lirf::Error);  // not std::bad_alloc

  c = bounds::small_config();
  c.batch_size = INT_MAX;
  const std::string batch = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(batch, "SacConfig: batch_size must be at most 1048576 (got 2147483647)"), batch);
  // (Constructed only once refused: unfixed code would allocate a few GB for it.)
  if (contains(batch, "batch_size")) CHECK_THROWS_AS(bounds::SmallSac(c, rng), lirf::Error);
  c.batch_size = 1 << 20;  // the largest allowed
  CHECK_NOTHROW(c.validate());

  // The buffer's bytes depend on the dimensions, which only Sac knows: 512-D observations make a
  // transition 4136 bytes, so a buffer that validate() passes may still not fit.
  c = bounds::small_config();
  const std::uint64_t transition = (2 * 512 + 8 + 2) * sizeof(float);
  c.buffer_size = static_cast<long>(bounds::physical_memory() / transition + 1);
  CHECK_NOTHROW(c.validate());
  const std::string wide = error_text([&] { bounds::WideSac sac(c, rng); });
  CHECK_MESSAGE(contains(wide, "SacConfig: buffer_size"), wide);
  CHECK(contains(wide, "x 4136 bytes"));
  CHECK(contains(error_text([&] { c.validate(0, 1); }), "dimensions must be positive"));
  // Large but possible sizes pass.
  c.buffer_size = 1'000'000;
  CHECK_NOTHROW(c.validate());
  CHECK_NOTHROW(bounds::SmallSac(bounds::small_config(), rng));
}

// observe() checked only the reward: a NaN observation or an action of 1e30 went into the
// replay buffer and poisoned every later batch that drew it.
TEST_CASE("Sac observe rejects non-finite observations and actions outside the unit box naming the value") {
  lirf::Rng rng(3);
  bounds::SmallSac sac(bounds::small_config(), rng);
  const lirf::Vec<3> o(1, 0, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  auto observe = [&](const lirf::Vec<3>& obs, float a, const lirf::Vec<3>& next) {
    return error_text([&] { sac.observe(obs, lirf::Vec<1>(a), 0.5f, next, false); });
  };
  const std::string bad_obs = observe(lirf::Vec<3>(1, nan, 0), 0, o);
  CHECK_MESSAGE(contains(bad_obs, "Sac::observe: non-finite observation at step 0 (got 1 nan 0)"), bad_obs);
  const std::string bad_next = observe(o, 0, lirf::Vec<3>(0, 0, -inf));
  CHECK_MESSAGE(contains(bad_next, "Sac::observe: non-finite next observation at step 0 (got 0 0 -inf)"), bad_next);
  const std::string big = observe(o, 1e30f, o);
  CHECK_MESSAGE(contains(big, "Sac::observe: action outside [-1, 1] at step 0 (got 1.00000002e+30)"), big);
  CHECK(contains(observe(o, nan, o), "action outside [-1, 1]"));
  CHECK(contains(observe(o, -inf, o), "action outside [-1, 1]"));
  CHECK(contains(observe(o, std::nextafter(1.0f, 2.0f), o), "action outside [-1, 1]"));
  CHECK(contains(observe(o, std::nextafter(-1.0f, -2.0f), o), "action outside [-1, 1]"));
  CHECK(sac.steps() == 0);
  CHECK(sac.replay().size() == 0);

  // The squashed Gaussian reaches exactly +-1 in float (tanh of a large pre-activation), and
  // the uniform warm-up actions may round to them: both ends are actions.
  lirf::Matrix head(2, 1);
  head << 100.0f, 0.0f;
  lirf::Vec<1> a;
  lirf::SquashedGaussian<1>::mode(head, a);
  REQUIRE(a[0] == 1.0f);
  sac.observe(o, a, 0.5f, o, false);
  sac.observe(o, -a, 0.5f, o, false);
  sac.observe(o, lirf::Vec<1>(0.25f), 0.5f, o, true);
  CHECK(sac.steps() == 3);
  CHECK(sac.replay().size() == 3);
}
