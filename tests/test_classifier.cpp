// Unit tests of include/lirf/reward/classifier.hpp and the stage configurations
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include <climits>
#include <cstdint>

#include "support/reward_fixtures.hpp"

using namespace reward_test;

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
  using RedPipelineConfig = lirf::BasicLirfPipelineConfig<lirf::BasicSacConfig<lirf::Ar1NoiseConfig>>;
  rejects(RedPipelineConfig{}, [](RedPipelineConfig& c) {
    c.lirf_task = c.task;
    c.lirf_task->noise.beta = 1;
  }, "beta");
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
    n.set_params(params);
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

// Bytes of physical memory, computed here rather than by the header under test.
static std::uint64_t machine_memory() {
  return static_cast<std::uint64_t>(::sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(::sysconf(_SC_PAGE_SIZE));
}
using SmallClassifier = lirf::SuccessClassifier<lirf::Mlp<4, 8, 1>>;

// positive_capacity 2^40 passed validate() and died as std::bad_alloc.
TEST_CASE("ClassifierConfig refuses frame capacities and batches no machine can hold") {
  lirf::Rng rng(2);
  lirf::ClassifierConfig c;
  c.positive_capacity = 1L << 40;
  const std::string pos = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(pos, "ClassifierConfig: positive_capacity"), pos);
  CHECK(contains(pos, "(got 1099511627776)"));
  CHECK_THROWS_AS(SmallClassifier(c, rng), lirf::Error);  // not std::bad_alloc

  c = {};
  c.negative_capacity = 1L << 40;
  CHECK(contains(error_text([&] { c.validate(); }), "ClassifierConfig: negative_capacity"));
  CHECK_THROWS_AS(SmallClassifier(c, rng), lirf::Error);

  // Each fits alone but not both: the two buffers share the machine.
  c = {};
  const std::uint64_t half = machine_memory() / (2 * 4 * sizeof(float)) + 1;  // 4-D frames
  c.positive_capacity = c.negative_capacity = static_cast<long>(half);
  const std::string both = error_text([&] { SmallClassifier d(c, rng); });
  CHECK_MESSAGE(contains(both, "ClassifierConfig"), both);
  CHECK(contains(both, "physical memory"));

  c = {};
  c.batch_size = INT_MAX;
  const std::string batch = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(batch, "ClassifierConfig: batch_size must be at most 1048576 (got 2147483647)"), batch);
  if (contains(batch, "batch_size")) CHECK_THROWS_AS(SmallClassifier(c, rng), lirf::Error);

  c = {};
  CHECK_NOTHROW(c.validate());
  CHECK(contains(error_text([&] { c.validate(-4); }), "frame_dim must be positive"));
  CHECK_NOTHROW(SmallClassifier(c, rng));
}

