// Statistics over seeds (lirf/experiment/statistics.hpp) against values worked out by hand, and
// the bootstrap's defining properties: stratification, determinism given the Rng.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "lirf/experiment/statistics.hpp"

TEST_CASE("statistics: mean and sample standard deviation by hand") {
  const std::vector<double> x{1, 2, 3, 4, 10};
  CHECK(lirf::mean_of(x) == doctest::Approx(4.0));
  // Deviations -3 -2 -1 0 6, squares summing to 50, over n - 1 = 4: sqrt(12.5).
  CHECK(lirf::sample_std(x) == doctest::Approx(std::sqrt(12.5)));
  CHECK(std::isnan(lirf::sample_std({0.5})));
  CHECK(std::isnan(lirf::mean_of({})));
}

TEST_CASE("statistics: the interquartile mean drops floor(n/4) scores from each end") {
  CHECK(lirf::interquartile_mean({10, 1, 4, 3, 2}) == doctest::Approx(3.0));        // n 5: mean of 2 3 4
  CHECK(lirf::interquartile_mean({8, 7, 6, 5, 4, 3, 2, 1}) == doctest::Approx(4.5));  // n 8: mean of 3..6
  CHECK(lirf::interquartile_mean({0, 1, 1, 10}) == doctest::Approx(1.0));           // n 4: mean of 1 1
  CHECK(lirf::interquartile_mean({0.2, 0.4, 0.9}) == doctest::Approx(0.5));         // n 3: nothing cut
  CHECK(std::isnan(lirf::interquartile_mean({})));
}

TEST_CASE("statistics: quantiles interpolate linearly between order statistics") {
  CHECK(lirf::quantile({4, 1, 3, 2}, 0.25) == doctest::Approx(1.75));
  CHECK(lirf::quantile({0, 10}, 0.975) == doctest::Approx(9.75));
  CHECK(lirf::quantile({0, 10}, 0.0) == 0.0);
  CHECK(lirf::quantile({7}, 0.5) == 7.0);
  CHECK_THROWS_AS(lirf::quantile({}, 0.5), lirf::Error);
  CHECK_THROWS_AS(lirf::quantile({1}, 1.5), lirf::Error);
}

TEST_CASE("statistics: the stratified bootstrap resamples within each task") {
  lirf::Rng rng(3);
  // Two runs per task, equal within a task: every stratified replicate keeps two runs of each
  // task, so the mean is 0.5 in all of them. Resampling all four runs together would not.
  const auto ci = lirf::stratified_bootstrap_ci({{0, 0}, {1, 1}}, lirf::mean_of, rng, 2000);
  CHECK(ci.lo == 0.5);
  CHECK(ci.hi == 0.5);
  // One task with runs 0 and 1: replicate means 0, 0.5, 1 with odds 1:2:1, so the 95% interval
  // reaches both ends.
  const auto wide = lirf::stratified_bootstrap_ci({{0, 1}}, lirf::mean_of, rng, 4000);
  CHECK(wide.lo == 0.0);
  CHECK(wide.hi == 1.0);
  // A single run: nothing to resample.
  const auto one = lirf::stratified_bootstrap_ci({{0.3}}, lirf::interquartile_mean, rng, 100);
  CHECK(one.lo == doctest::Approx(0.3));
  CHECK(one.hi == doctest::Approx(0.3));
  CHECK_THROWS_AS(lirf::stratified_bootstrap_ci({{0.1}, {}}, lirf::mean_of, rng, 10), lirf::Error);
}

TEST_CASE("statistics: the bootstrap is deterministic given the seed and brackets the estimate") {
  const std::vector<std::vector<double>> runs{{0.61, 0.70, 0.58, 0.66, 0.74}, {0.80, 0.86, 0.83, 0.90, 0.79}};
  lirf::Rng a(11), b(11);
  const auto sa = lirf::seed_statistics(runs, a, 5000);
  const auto sb = lirf::seed_statistics(runs, b, 5000);
  CHECK(sa.iqm_ci.lo == sb.iqm_ci.lo);
  CHECK(sa.iqm_ci.hi == sb.iqm_ci.hi);
  CHECK(sa.mean_ci.lo == sb.mean_ci.lo);
  // Another seed draws other replicates: few of them, so that the intervals' ends differ.
  lirf::Rng d(11), e(12);
  const auto few_d = lirf::stratified_bootstrap_ci(runs, lirf::mean_of, d, 40);
  const auto few_e = lirf::stratified_bootstrap_ci(runs, lirf::mean_of, e, 40);
  CHECK((few_d.lo != few_e.lo || few_d.hi != few_e.hi));
  CHECK(sa.n == 10);
  CHECK(sa.mean == doctest::Approx(0.747));
  // Sorted: .58 .61 .66 .70 .74 .79 .80 .83 .86 .90; floor(10/4) = 2 cut at each end.
  CHECK(sa.iqm == doctest::Approx((0.66 + 0.70 + 0.74 + 0.79 + 0.80 + 0.83) / 6));
  CHECK(sa.iqm_ci.lo < sa.iqm);
  CHECK(sa.iqm_ci.hi > sa.iqm);
  CHECK(sa.mean_ci.lo < sa.mean);
  CHECK(sa.mean_ci.hi > sa.mean);
}
