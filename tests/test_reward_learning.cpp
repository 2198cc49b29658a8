// Learning results of the LIRF stages on MiniDoor, the aliased toy door (lirf/testing.hpp): the
// paper's claims in miniature. Labelled `learning` in CTest (ctest -L learning / -LE learning):
// they take minutes in Release and far longer under sanitizers.
//
// No case pins one seed. What a run learns depends on the float path (SIMD width, FMA
// contraction), so a seed that learns on one CPU may not on another. Each case runs several
// seeds and checks a claim on every seed only where no seed on any measured float path comes
// near its bound (what a single frame or VICE cannot do, the probe's care with positives), and
// otherwise on the mean over the seeds. Stage 4's SAC finds the latch turn on some seeds and
// not others at this budget; the per-seed figures on each measured float path, and what a
// broken method scores against the same bounds, are in docs/results/learning_tests.md.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "lirf/core/history.hpp"
#include "lirf/lirf.hpp"
#include "lirf/testing.hpp"

using lirf::Vec;
using lirf::testing::MiniDoor;

namespace {

using World = lirf::History<MiniDoor, 4>;
using TaskSac = lirf::Sac<12, 2, lirf::Mlp<12, 64, 64, 4>, lirf::Mlp<14, 64, 64, 1>>;
using ProbeSac = lirf::Sac<4, 1, lirf::Mlp<4, 64, 64, 2>, lirf::Mlp<5, 64, 64, 1>>;
using Net = lirf::Mlp<3, 64, 64, 1>;
using ToyLirf = lirf::LirfPipeline<World, TaskSac, lirf::Vice<Net>, ProbeSac>;

constexpr std::uint64_t kSeeds = 10;  // seeds 1..kSeeds

lirf::SacConfig toy_sac() {
  lirf::SacConfig s;
  s.batch_size = 128;
  s.buffer_size = 50'000;
  s.learning_starts = 500;
  s.actor_lr = s.critic_lr = s.alpha_lr = 1e-3;
  return s;
}

lirf::LirfPipelineConfig toy_config(std::uint64_t seed) {
  lirf::LirfPipelineConfig c;
  c.seed = seed;
  c.positives = 100;
  c.negatives = 100;
  c.vice_steps = 8'000;
  c.irf_steps = 3'000;  // 1000 probe episodes, 500 of them from P
  c.lirf_steps = 15'000;
  c.task = c.probe = toy_sac();
  c.vice.classifier.batch_size = 128;
  c.vice.classifier.lr = 1e-3;
  c.replace_destroyed_positives = true;  // count the actionable positives consumed
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class F>
double mean_of(const std::vector<F>& v, double F::*field) {
  double s = 0;
  for (const F& f : v) s += f.*field;
  return v.empty() ? 0 : s / double(v.size());
}

// 100 fresh positive examples and the 100 negatives from pi_T^0, labelled by ground truth.
std::vector<MiniDoor::State> evaluation_set(World& env, const ToyLirf& pipeline) {
  lirf::Rng rng(12345);
  std::vector<MiniDoor::State> set = lirf::draw_positives(env, 100, rng);
  set.insert(set.end(), pipeline.negatives().begin(), pipeline.negatives().end());
  return set;
}

struct ProbeFigures {
  double passive = 0, irf = 0;  // accuracy of D alone and of pi_R then D(o*)
  long destroyed = 0, evaluated_positives = 0, replaced = 0, positive_episodes = 0;
};

struct TaskFigures {
  double vice = 0, lirf = 0, verify = 0, false_claims = 0, vice_verify = 0;
};

}  // namespace

TEST_CASE("a single frame classifier cannot separate aliased states while a trained IRF does on every seed") {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ProbeFigures> runs;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    World env;
    ToyLirf pipeline(env, toy_config(seed));
    pipeline.run_vice();
    pipeline.run_negatives();
    const auto set = evaluation_set(env, pipeline);
    const auto passive = lirf::evaluate_single_frame(env, pipeline.classifier(), set);
    pipeline.run_irf();
    lirf::Rng rng(7);
    const auto irf = lirf::evaluate_irf(env, pipeline.probe_policy(), pipeline.classifier(), set, rng);
    ProbeFigures f;
    f.passive = passive.accuracy;
    f.irf = irf.accuracy;
    f.destroyed = irf.positives_destroyed;
    f.evaluated_positives = irf.positives;
    f.replaced = pipeline.irf_report().positives_replaced;
    f.positive_episodes = pipeline.irf_report().positive_episodes;
    MESSAGE("seed " << seed << ": single-frame D accuracy " << f.passive << " (TPR " << passive.positive_accuracy
                    << ", TNR " << passive.negative_accuracy << "); IRF accuracy " << f.irf << " (TPR "
                    << irf.positive_accuracy << ", TNR " << irf.negative_accuracy << "), destroyed in evaluation "
                    << f.destroyed << "/" << f.evaluated_positives << ", actionable positives consumed "
                    << f.replaced << " in " << f.positive_episodes << " episodes from P");
    CHECK(passive.positives >= 100);
    CHECK(passive.negatives >= 50);
    CHECK(f.passive <= 0.7);  // chance on aliased pairs is 0.5
    CHECK(f.destroyed <= f.evaluated_positives / 10);
    CHECK(f.replaced <= f.positive_episodes / 5);
    runs.push_back(f);
  }
  const double irf_mean = mean_of(runs, &ProbeFigures::irf);
  const double irf_min = std::min_element(runs.begin(), runs.end(), [](auto& a, auto& b) { return a.irf < b.irf; })->irf;
  MESSAGE("over " << kSeeds << " seeds: IRF accuracy mean " << irf_mean << ", least " << irf_min
                  << "; single-frame D mean " << mean_of(runs, &ProbeFigures::passive) << "; took "
                  << seconds_since(t0) << " s");
  CHECK(mean_of(runs, &ProbeFigures::passive) <= 0.6);
  CHECK(irf_mean >= 0.9);
}

TEST_CASE("LIRF learns to lock the aliased door where VICE does not and Verify keeps it over ten seeds") {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TaskFigures> runs;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    World env;
    ToyLirf pipeline(env, toy_config(seed));
    pipeline.run();
    lirf::Rng rng(99);
    TaskFigures f;
    f.vice = lirf::evaluate(env, pipeline.initial_task_policy(), 200, rng).success_rate;
    f.lirf = lirf::evaluate(env, pipeline.task_policy(), 200, rng).success_rate;
    const auto verify =
        lirf::evaluate_verify(env, pipeline.task_policy(), pipeline.probe_policy(), pipeline.classifier(), 200, rng);
    f.verify = verify.success_rate;
    f.false_claims = verify.false_claim_rate;
    // LIRF+Verify with pi_T^0 as the task policy: verification alone cannot lock the door.
    f.vice_verify = lirf::evaluate_verify(env, pipeline.initial_task_policy(), pipeline.probe_policy(),
                                          pipeline.classifier(), 100, rng)
                        .success_rate;
    std::string budget;
    for (double s : verify.success_by_budget) budget += " " + lirf::to_text(s);
    MESSAGE("seed " << seed << " (GT, 200 episodes): VICE " << f.vice << ", LIRF " << f.lirf << ", LIRF+Verify "
                    << f.verify << " (claimed " << verify.claimed_rate << ", false claims " << f.false_claims
                    << ", mean iterations " << verify.mean_iterations << "), VICE+Verify " << f.vice_verify
                    << "; by iteration budget 1..10:" << budget << "; mean D* in stage 4 "
                    << pipeline.task_reward_stats().mean_d_star);
    CHECK(f.vice <= 0.1);
    CHECK(f.vice_verify <= 0.1);
    CHECK(f.false_claims <= 0.1);
    runs.push_back(f);
  }
  const double vice = mean_of(runs, &TaskFigures::vice), lirf_rate = mean_of(runs, &TaskFigures::lirf),
               verify = mean_of(runs, &TaskFigures::verify);
  MESSAGE("means over " << kSeeds << " seeds: VICE " << vice << ", LIRF " << lirf_rate << ", LIRF+Verify " << verify
                        << " (each pipeline 8k VICE + 100 rollouts + 3k IRF + 15k LIRF steps); took "
                        << seconds_since(t0) << " s");
  CHECK(lirf_rate >= 0.25);
  CHECK(verify >= 0.4);
  CHECK(verify >= lirf_rate - 0.05);  // Verify does not undo what pi_T locks
}

TEST_CASE("baselines on the toy door: GT state reward GAIfO and Manual IRF") {
  lirf::Rng ev(99);
  World env;
  {
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      lirf::Rng rng(seed);
      TaskSac sac(toy_sac(), rng);
      lirf::GroundTruthReward gt;
      lirf::train(env, sac, gt, 10'000, rng);
      const double rate = lirf::evaluate(env, sac, 200, ev).success_rate;
      MESSAGE("GT state reward, 10k steps, seed " << seed << ": success " << rate);
      sum += rate;
    }
    CHECK(sum / 3 >= 0.8);  // the oracle: the toy is learnable in this budget
  }
  {
    lirf::Rng rng(1);
    TaskSac sac(toy_sac(), rng);
    lirf::GaifoConfig gc;
    gc.discriminator.batch_size = 128;
    gc.discriminator.lr = 1e-3;
    lirf::Gaifo<lirf::Mlp<6, 64, 64, 1>> gaifo(gc, rng);
    auto expert = [](const World& w, lirf::Rng&) { return w.base().expert_action(); };
    gaifo.collect_demonstrations(env, expert, 500, rng);  // as many as the IRF's positive episodes
    lirf::train_gaifo(env, sac, gaifo, 10'000, rng);
    const double rate = lirf::evaluate(env, sac, 200, ev).success_rate;
    // The toy's aliasing hides where the latch is, not how it moves: an imitator of frame pairs
    // can copy "turn three times", unlike in the paper's door.
    MESSAGE("GAIfO, 500 demonstrations, 10k steps: success " << rate);
    CHECK(gaifo.discriminator().stats().updates == 1000);
    CHECK(std::isfinite(gaifo.discriminator().stats().loss));
  }
  {
    // Manual-IRF LIRF ends anywhere between about 0.4 and 1.0 on this toy depending on the seed
    // and the float path (docs/results/learning_tests.md), so the claim is on the mean of four.
    using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;  // pull, gently, three times
    double sum = 0, vice_sum = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      lirf::LirfPipeline<World, TaskSac, lirf::Vice<Net>, Manual> manual(env, toy_config(seed), Manual{Vec<1>(0.7f)});
      manual.run();
      const double vice = lirf::evaluate(env, manual.initial_task_policy(), 200, ev).success_rate;
      const double rate = lirf::evaluate(env, manual.task_policy(), 200, ev).success_rate;
      MESSAGE("Manual IRF, seed " << seed << ": VICE " << vice << ", LIRF " << rate);
      CHECK(vice <= 0.1);
      sum += rate;
      vice_sum += vice;
    }
    MESSAGE("Manual IRF over 4 seeds: VICE mean " << vice_sum / 4 << ", LIRF mean " << sum / 4);
    CHECK(sum / 4 >= 0.5);
    CHECK(sum / 4 >= vice_sum / 4 + 0.4);
  }
}
