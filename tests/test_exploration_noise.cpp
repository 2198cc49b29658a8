// Unit tests of include/lirf/rl/exploration_noise.hpp: the noises' contracts, their draws, and
// the statistics each promises (Sac's use of them is in test_sac.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lirf/rl/exploration_noise.hpp"
#include "support/allocation_counter.hpp"
#include "support/error_text.hpp"

namespace {

using lirf::Ar1Noise;
using lirf::ExplorationNoise;
using lirf::PinkLikeNoise;
using lirf::Vec;
using lirf::WhiteNoise;

struct NoReset {  // a noise that cannot restart
  struct Config : lirf::WhiteNoiseConfig {};
  explicit NoReset(const Config&) {}
  Vec<2> next(lirf::Rng&) { return Vec<2>::Zero(); }
};
struct DoubleNoise {  // a noise of doubles, not Scalars
  using Config = lirf::WhiteNoiseConfig;
  explicit DoubleNoise(const Config&) {}
  void reset() {}
  Eigen::Vector2d next(lirf::Rng&) { return Eigen::Vector2d::Zero(); }
};
struct ByValue {  // a noise may return its draw by value
  using Config = lirf::WhiteNoiseConfig;
  explicit ByValue(const Config&) {}
  void reset() {}
  Vec<2> next(lirf::Rng&) { return Vec<2>::Zero(); }
};

static_assert(ExplorationNoise<WhiteNoise<2>, 2> && ExplorationNoise<Ar1Noise<1>, 1> &&
              ExplorationNoise<PinkLikeNoise<3>, 3> && ExplorationNoise<ByValue, 2>);
static_assert(!ExplorationNoise<Ar1Noise<2>, 3>);  // noise for another number of actions
static_assert(!ExplorationNoise<NoReset, 2>);
static_assert(!ExplorationNoise<DoubleNoise, 2>);
static_assert(!ExplorationNoise<int, 1>);

// `episodes` episodes of `length` draws of a fresh noise N, reset before each, from one Rng.
template <class N>
std::vector<Vec<N::dims>> draws(const typename N::Config& cfg, int episodes, int length, std::uint64_t seed = 11) {
  N noise(cfg);
  lirf::Rng rng(seed);
  std::vector<Vec<N::dims>> out;
  for (int e = 0; e < episodes; ++e) {
    noise.reset();
    for (int t = 0; t < length; ++t) out.push_back(noise.next(rng));
  }
  return out;
}

// Action dimension 0 of `draws`, and its correlation at a lag within an episode, across an
// episode's end, and with dimension 1 at the same step.
struct Stats {
  double mean = 0, var = 0, lag1 = 0, lag10 = 0, across = 0, between_dims = 0;
};
template <int A>
Stats stats(const std::vector<Vec<A>>& x, int episodes, int length) {
  Stats s;
  const double n = static_cast<double>(x.size());
  for (const auto& v : x) s.mean += v[0] / n;
  for (const auto& v : x) s.var += (v[0] - s.mean) * (v[0] - s.mean) / n;
  auto d = [&](int e, int t, int i) { return x[static_cast<std::size_t>(e * length + t)][i] - s.mean; };
  auto within = [&](int lag) {
    double sum = 0;
    int k = 0;
    for (int e = 0; e < episodes; ++e)
      for (int t = 0; t + lag < length; ++t, ++k) sum += d(e, t, 0) * d(e, t + lag, 0);
    return sum / k / s.var;
  };
  s.lag1 = within(1);
  s.lag10 = within(10);
  double sum = 0;  // an episode's last draw against the next episode's first
  for (int e = 0; e + 1 < episodes; ++e) sum += d(e, length - 1, 0) * d(e + 1, 0, 0);
  s.across = sum / (episodes - 1) / s.var;
  if constexpr (A > 1) {
    double c = 0;
    for (const auto& v : x) c += (v[0] - s.mean) * v[1] / n;
    s.between_dims = c / s.var;
  }
  return s;
}

template <int A> struct White : WhiteNoise<A> { static constexpr int dims = A; using WhiteNoise<A>::WhiteNoise; };
template <int A> struct Red : Ar1Noise<A> { static constexpr int dims = A; using Ar1Noise<A>::Ar1Noise; };
template <int A> struct Pink : PinkLikeNoise<A> { static constexpr int dims = A; using PinkLikeNoise<A>::PinkLikeNoise; };

}  // namespace

TEST_CASE("the noise configs reject bad values naming the field and the value") {
  const std::string none = "<no lirf::Error>";
  auto beta = [](double b) {
    lirf::Ar1NoiseConfig c;
    c.beta = b;
    return error_text([&] { c.validate(); });
  };
  CHECK(beta(1) == "Ar1NoiseConfig: beta must be in [0, 1) (got 1)");
  CHECK(beta(-0.1) == "Ar1NoiseConfig: beta must be in [0, 1) (got -0.1)");
  CHECK(contains(beta(std::nan("")), "beta must be in [0, 1) (got nan)"));
  CHECK(contains(beta(INFINITY), "beta must be in [0, 1)"));
  CHECK(beta(0) == none);
  CHECK(beta(0.999) == none);
  auto octaves = [](int k) {
    lirf::PinkLikeNoiseConfig c;
    c.octaves = k;
    return error_text([&] { c.validate(); });
  };
  CHECK(octaves(0) == "PinkLikeNoiseConfig: octaves must be in [1, 16] (got 0)");
  CHECK(octaves(17) == "PinkLikeNoiseConfig: octaves must be in [1, 16] (got 17)");
  CHECK(contains(octaves(-1), "(got -1)"));
  CHECK(octaves(1) == none);
  CHECK(octaves(lirf::PinkLikeNoiseConfig::max_octaves) == none);
  CHECK(lirf::Ar1NoiseConfig{}.beta == 0.9);
  CHECK(lirf::PinkLikeNoiseConfig{}.octaves == 6);
  // A noise is never built from a bad config.
  CHECK(contains(error_text([] { [[maybe_unused]] Ar1Noise<2> n({.beta = 1}); }), "beta"));
  CHECK(contains(error_text([] { [[maybe_unused]] PinkLikeNoise<2> n({.octaves = 0}); }), "octaves"));
}

TEST_CASE("white noise draws one standard normal per action dimension in order") {
  WhiteNoise<3> noise;
  lirf::Rng a(4), b(4);
  for (int t = 0; t < 10; ++t) {
    if (t == 5) noise.reset();  // changes nothing
    const Vec<3> eps = noise.next(a);
    for (int i = 0; i < 3; ++i) CHECK(eps[i] == static_cast<lirf::Scalar>(b.normal()));
  }
  CHECK(a.bits() == b.bits());
}

TEST_CASE("AR(1) noise with beta 0 and pink-like noise of one octave are white noise, draw for draw") {
  const auto white = draws<White<2>>({}, 5, 20);
  CHECK(draws<Red<2>>({.beta = 0}, 5, 20) == white);
  CHECK(draws<Pink<2>>({.octaves = 1}, 5, 20) == white);
  CHECK(draws<Red<2>>({.beta = 0.5}, 5, 20) != white);
}

TEST_CASE("an episode's first draw is a fresh standard normal whatever came before") {
  // After reset, AR(1) noise keeps nothing of its past: its first draw is the white draw; the
  // pink-like one is the octaves' fresh draws (octave by octave) summed, over sqrt(K).
  Ar1Noise<2> red({.beta = 0.95});
  PinkLikeNoise<2> pink({.octaves = 4});
  lirf::Rng warm(3);
  for (int t = 0; t < 30; ++t) {
    red.next(warm);
    pink.next(warm);
  }
  red.reset();
  pink.reset();
  lirf::Rng a(8), b(8);
  const Vec<2> first = red.next(a);
  CHECK(first[0] == static_cast<lirf::Scalar>(b.normal()));
  CHECK(first[1] == static_cast<lirf::Scalar>(b.normal()));
  lirf::Rng c(9), d(9);
  const Vec<2> p = pink.next(c);
  lirf::Scalar xi[4][2];
  for (auto& k : xi)
    for (auto& x : k) x = static_cast<lirf::Scalar>(d.normal());
  for (int i = 0; i < 2; ++i) CHECK(p[i] == (xi[0][i] + xi[1][i] + xi[2][i] + xi[3][i]) / 2);
  // Without a reset the second draw keeps beta of the first.
  lirf::Rng e(10), f(10);
  const Vec<2> second = red.next(e);
  const auto xi0 = static_cast<lirf::Scalar>(f.normal());
  CHECK(second[0] == doctest::Approx(0.95 * first[0] + std::sqrt(1 - 0.95 * 0.95) * xi0).epsilon(1e-5));
}

TEST_CASE("AR(1) noise is standard normal with correlation beta at lag 1 within an episode only") {
  const int episodes = 400, length = 50;
  for (double beta : {0.0, 0.5, 0.9}) {
    CAPTURE(beta);
    const Stats s = stats(draws<Red<2>>({.beta = beta}, episodes, length), episodes, length);
    MESSAGE("beta " << beta << ": mean " << s.mean << " var " << s.var << " lag-1 " << s.lag1 << " lag-10 "
                    << s.lag10 << " across " << s.across << " between dims " << s.between_dims);
    CHECK(std::abs(s.mean) < (beta == 0.9 ? 0.08 : 0.03));  // correlated draws: fewer independent ones
    CHECK(s.var == doctest::Approx(1).epsilon(0.06));
    CHECK(s.lag1 == doctest::Approx(beta).epsilon(0.05).scale(1));
    CHECK(s.lag10 == doctest::Approx(std::pow(beta, 10)).epsilon(0.06).scale(1));
    CHECK(std::abs(s.across) < 0.12);
    CHECK(std::abs(s.between_dims) < 0.04);
  }
}

TEST_CASE("pink-like noise is standard normal and correlated over many time scales") {
  // Six octaves: the lag-1 correlation is the mean of beta_k = 1 - 2^-k, k = 0..5, about 0.67,
  // and at lag 10 the mean of beta_k^10, about 0.26. AR(1) noise with the same lag-1
  // correlation keeps 0.67^10 = 0.02 at lag 10: the slow octaves are what make it pink.
  const int episodes = 400, length = 50;
  double lag1 = 0, lag10 = 0;
  for (int k = 0; k < 6; ++k) {
    const double beta = 1 - std::ldexp(1.0, -k);
    lag1 += beta / 6;
    lag10 += std::pow(beta, 10) / 6;
  }
  const Stats s = stats(draws<Pink<2>>({.octaves = 6}, episodes, length), episodes, length);
  MESSAGE("pink, 6 octaves: mean " << s.mean << " var " << s.var << " lag-1 " << s.lag1 << " (" << lag1
                                   << ") lag-10 " << s.lag10 << " (" << lag10 << ") across " << s.across);
  CHECK(std::abs(s.mean) < 0.1);
  CHECK(s.var == doctest::Approx(1).epsilon(0.1));
  CHECK(s.lag1 == doctest::Approx(lag1).epsilon(0.05).scale(1));
  CHECK(s.lag10 == doctest::Approx(lag10).epsilon(0.08).scale(1));
  CHECK(s.lag10 > 5 * std::pow(lag1, 10));
  CHECK(std::abs(s.across) < 0.12);
  CHECK(std::abs(s.between_dims) < 0.06);
}

TEST_CASE("the noises allocate nothing per step") {
  WhiteNoise<4> white;
  Ar1Noise<4> red;
  PinkLikeNoise<4> pink({.octaves = 16});
  lirf::Rng rng(1);
  float sink = 0;
  const long before = heap_allocations();
  for (int t = 0; t < 1000; ++t) {
    if (t % 100 == 0) {
      white.reset();
      red.reset();
      pink.reset();
    }
    sink += white.next(rng)[0] + red.next(rng)[1] + pink.next(rng)[3];
  }
  const long during = heap_allocations() - before;
  { std::vector<int> probe(100); CHECK(heap_allocations() > before); }  // the counter is live
  CHECK(during == 0);
  CHECK(std::isfinite(sink));
}
