// Sizes and values a learner must refuse with a clear lirf::Error rather than die on later:
// buffers and batches that no machine can hold (std::bad_alloc, or the machine's memory) and
// transitions that would poison the replay buffer.
#include <doctest/doctest.h>
#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "lirf/reward/classifier.hpp"
#include "lirf/rl/sac.hpp"
#include "support/error_text.hpp"

namespace {

using SmallSac = lirf::Sac<3, 1, lirf::Mlp<3, 16, 2>, lirf::Mlp<4, 16, 1>>;
using WideSac = lirf::Sac<512, 8, lirf::Mlp<512, 8, 16>, lirf::Mlp<520, 8, 1>>;
using SmallClassifier = lirf::SuccessClassifier<lirf::Mlp<4, 8, 1>>;

lirf::SacConfig small_config() {
  lirf::SacConfig c;
  c.batch_size = 8;
  c.buffer_size = 1000;
  return c;
}

std::uint64_t physical_memory() {
  return static_cast<std::uint64_t>(::sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(::sysconf(_SC_PAGE_SIZE));
}

}  // namespace

// buffer_size 2^40 and batch_size INT_MAX passed validate() and died as std::bad_alloc.
TEST_CASE("SacConfig refuses buffer and batch sizes no machine can hold naming the field") {
  lirf::Rng rng(1);
  lirf::SacConfig c = small_config();
  c.buffer_size = 1L << 40;
  const std::string msg = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(msg, "SacConfig: buffer_size"), msg);
  CHECK(contains(msg, "physical memory"));
  CHECK(contains(msg, "(got 1099511627776)"));
  CHECK_THROWS_AS(SmallSac(c, rng), lirf::Error);  // not std::bad_alloc

  c = small_config();
  c.batch_size = INT_MAX;
  const std::string batch = error_text([&] { c.validate(); });
  CHECK_MESSAGE(contains(batch, "SacConfig: batch_size must be at most 1048576 (got 2147483647)"), batch);
  // (Constructed only once refused: unfixed code would allocate a few GB for it.)
  if (contains(batch, "batch_size")) CHECK_THROWS_AS(SmallSac(c, rng), lirf::Error);
  c.batch_size = 1 << 20;  // the largest allowed
  CHECK_NOTHROW(c.validate());

  // The buffer's bytes depend on the dimensions, which only Sac knows: 512-D observations make a
  // transition 4136 bytes, so a buffer that validate() passes may still not fit.
  c = small_config();
  const std::uint64_t transition = (2 * 512 + 8 + 2) * sizeof(float);
  c.buffer_size = static_cast<long>(physical_memory() / transition + 1);
  CHECK_NOTHROW(c.validate());
  const std::string wide = error_text([&] { WideSac sac(c, rng); });
  CHECK_MESSAGE(contains(wide, "SacConfig: buffer_size"), wide);
  CHECK(contains(wide, "x 4136 bytes"));
  CHECK(contains(error_text([&] { c.validate(0, 1); }), "dimensions must be positive"));
  // Large but possible sizes pass.
  c.buffer_size = 1'000'000;
  CHECK_NOTHROW(c.validate());
  CHECK_NOTHROW(SmallSac(small_config(), rng));
}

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
  const std::uint64_t half = physical_memory() / (2 * 4 * sizeof(float)) + 1;  // 4-D frames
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

// observe() checked only the reward: a NaN observation or an action of 1e30 went into the
// replay buffer and poisoned every later batch that drew it.
TEST_CASE("Sac observe rejects non-finite observations and actions outside the unit box naming the value") {
  lirf::Rng rng(3);
  SmallSac sac(small_config(), rng);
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
