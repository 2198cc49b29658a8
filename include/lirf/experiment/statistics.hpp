#pragma once
// Statistics over seeds for a table cell, as the paper reports them and as reviewers now ask
// for them (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice", and their
// library rliable):
//   - mean and sample standard deviation (divisor n - 1; the paper's "±" does not say which, and
//     over 5 seeds the sample one is the usual choice),
//   - interquartile mean: the mean of the middle half, after removing floor(n / 4) scores from
//     each end of the sorted scores (scipy.stats.trim_mean at 0.25, rliable's aggregate_iqm),
//   - a stratified bootstrap confidence interval: every replicate resamples the runs of each task
//     with replacement, independently per task, keeping the number of runs per task, and applies
//     the statistic to the resampled scores of all tasks together; the interval is the
//     percentile one, the (1 - c) / 2 and (1 + c) / 2 quantiles of the replicates with linear
//     interpolation between order statistics (numpy's default, what rliable's `percentile`
//     method uses). For one task it is the ordinary bootstrap over seeds.
// All of it is deterministic given the Rng it is handed. No Bullet, no I/O.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"

namespace lirf {

inline double mean_of(const std::vector<double>& x) {
  if (x.empty()) return NAN;
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// Sample standard deviation (n - 1); NaN for fewer than two values.
inline double sample_std(const std::vector<double>& x) {
  if (x.size() < 2) return NAN;
  const double m = mean_of(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

// The interquartile mean (25% trimmed at each end); NaN for no values.
inline double interquartile_mean(std::vector<double> x) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const std::size_t cut = x.size() / 4;
  double s = 0;
  for (std::size_t i = cut; i < x.size() - cut; ++i) s += x[i];
  return s / static_cast<double>(x.size() - 2 * cut);
}

// The q-quantile (q in [0, 1]) with linear interpolation between order statistics.
inline double quantile(std::vector<double> x, double q) {
  require(!x.empty(), "quantile", "needs at least one value", x.size());
  require(q >= 0 && q <= 1, "quantile", "q must be in [0, 1]", q);
  std::sort(x.begin(), x.end());
  const double h = q * static_cast<double>(x.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

struct Interval {
  double lo = NAN, hi = NAN;
};

// The statistic a bootstrap estimates, on the scores of all tasks together.
using Statistic = std::function<double(const std::vector<double>&)>;

// The stratified bootstrap percentile interval of `statistic` over `runs_by_task` (one vector of
// run scores per task, each non-empty), `replicates` replicates at `confidence`.
inline Interval stratified_bootstrap_ci(const std::vector<std::vector<double>>& runs_by_task,
                                        const Statistic& statistic, Rng& rng, int replicates = 50'000,
                                        double confidence = 0.95) {
  const char* w = "stratified_bootstrap_ci";
  require(!runs_by_task.empty(), w, "needs at least one task", 0);
  for (const auto& runs : runs_by_task) require(!runs.empty(), w, "every task needs at least one run", 0);
  require(replicates >= 1, w, "replicates must be at least 1", replicates);
  require(confidence > 0 && confidence < 1, w, "confidence must be in (0, 1)", confidence);
  std::vector<double> estimates(static_cast<std::size_t>(replicates));
  std::vector<double> sample;
  for (double& e : estimates) {
    sample.clear();
    for (const auto& runs : runs_by_task)
      for (std::size_t i = 0; i < runs.size(); ++i) sample.push_back(runs[rng.index(runs.size())]);
    e = statistic(sample);
  }
  return {quantile(estimates, (1 - confidence) / 2), quantile(estimates, (1 + confidence) / 2)};
}

// One table cell over its seeds: what report.md prints beside the paper's figure.
struct SeedStatistics {
  std::size_t n = 0;
  double mean = NAN, std = NAN, iqm = NAN;
  Interval iqm_ci, mean_ci;  // 95% bootstrap intervals of the IQM and of the mean
};

inline SeedStatistics seed_statistics(const std::vector<std::vector<double>>& runs_by_task, Rng& rng,
                                      int replicates = 50'000) {
  SeedStatistics s;
  std::vector<double> all;
  for (const auto& runs : runs_by_task) all.insert(all.end(), runs.begin(), runs.end());
  s.n = all.size();
  if (all.empty()) return s;
  s.mean = mean_of(all);
  s.std = sample_std(all);
  s.iqm = interquartile_mean(all);
  s.iqm_ci = stratified_bootstrap_ci(runs_by_task, interquartile_mean, rng, replicates);
  s.mean_ci = stratified_bootstrap_ci(runs_by_task, mean_of, rng, replicates);
  return s;
}

}  // namespace lirf
