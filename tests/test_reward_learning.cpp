// Learning results of the LIRF stages on MiniDoor, the aliased toy door (lirf/testing.hpp):
// the paper's claims in miniature. Fixed seeds and thresholds a broken stage misses; each case
// prints its figures. Labelled `learning` in CTest (ctest -L learning / -LE learning): they take
// seconds in Release and far longer under sanitizers.
#include <doctest/doctest.h>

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

// 100 fresh positive examples and the 100 negatives from pi_T^0, labelled by ground truth.
std::vector<MiniDoor::State> evaluation_set(World& env, const ToyLirf& lirf) {
  lirf::Rng rng(12345);
  std::vector<MiniDoor::State> set = lirf::draw_positives(env, 100, rng);
  set.insert(set.end(), lirf.negatives().begin(), lirf.negatives().end());
  return set;
}

}  // namespace

TEST_CASE("a single frame classifier cannot separate aliased states while a trained IRF does") {
  World env;
  ToyLirf lirf(env, toy_config(1));
  const auto t0 = std::chrono::steady_clock::now();
  lirf.run_vice();
  lirf.run_negatives();
  const auto set = evaluation_set(env, lirf);
  const auto passive = lirf::evaluate_single_frame(env, lirf.classifier(), set);
  lirf.run_irf();
  lirf::Rng rng(7);
  const auto irf = lirf::evaluate_irf(env, lirf.probe_policy(), lirf.classifier(), set, rng);
  MESSAGE("single-frame D: accuracy " << passive.accuracy << " (TPR " << passive.positive_accuracy << ", TNR "
                                      << passive.negative_accuracy << ", mean D+ " << passive.mean_d_positive
                                      << ", D- " << passive.mean_d_negative << ")");
  MESSAGE("IRF pi_R then D(o*): accuracy " << irf.accuracy << " (TPR " << irf.positive_accuracy << ", TNR "
                                           << irf.negative_accuracy << ", mean D+ " << irf.mean_d_positive
                                           << ", D- " << irf.mean_d_negative << "), destroyed in evaluation "
                                           << irf.positives_destroyed << "/" << irf.positives);
  MESSAGE("IRF training: " << lirf.irf_report().episodes << " episodes, " << lirf.irf_report().positive_episodes
                           << " from P, actionable positives consumed " << lirf.irf_report().positives_replaced);
  MESSAGE("VICE + negatives + IRF took " << seconds_since(t0) << " s");
  CHECK(passive.positives >= 100);
  CHECK(passive.negatives >= 50);
  CHECK(passive.accuracy <= 0.65);  // chance on aliased pairs is 0.5
  CHECK(irf.accuracy >= 0.9);
  CHECK(irf.positives_destroyed <= irf.positives / 10);
  CHECK(lirf.irf_report().positives_replaced <= lirf.irf_report().positive_episodes / 5);
}

TEST_CASE("LIRF learns to lock the aliased door where VICE does not and Verify keeps it") {
  World env;
  ToyLirf lirf(env, toy_config(5));
  const auto t0 = std::chrono::steady_clock::now();
  lirf.run();
  const double took = seconds_since(t0);
  lirf::Rng rng(99);
  const double vice = lirf::evaluate(env, lirf.initial_task_policy(), 200, rng).success_rate;
  const double lirf_rate = lirf::evaluate(env, lirf.task_policy(), 200, rng).success_rate;
  const auto verify = lirf::evaluate_verify(env, lirf.task_policy(), lirf.probe_policy(), lirf.classifier(), 200, rng);
  // LIRF+Verify with pi_T^0 as the task policy: verification alone cannot lock the door.
  const auto vice_verify =
      lirf::evaluate_verify(env, lirf.initial_task_policy(), lirf.probe_policy(), lirf.classifier(), 100, rng);
  MESSAGE("success rates (GT, 200 episodes): VICE " << vice << ", LIRF " << lirf_rate << ", LIRF+Verify "
                                                    << verify.success_rate << " (claimed " << verify.claimed_rate
                                                    << ", false claims " << verify.false_claim_rate
                                                    << ", mean iterations " << verify.mean_iterations
                                                    << "), VICE+Verify " << vice_verify.success_rate);
  std::string budget;
  for (double s : verify.success_by_budget) budget += " " + lirf::to_text(s);
  MESSAGE("LIRF+Verify success by iteration budget 1..10:" << budget);
  MESSAGE("pipeline (8k VICE + 100 rollouts + 3k IRF + 15k LIRF steps) took " << took << " s; mean D(o*) in LIRF "
                                                                               << lirf.task_reward_stats().mean_d_star);
  CHECK(vice <= 0.1);
  CHECK(vice_verify.success_rate <= 0.1);
  CHECK(lirf_rate >= 0.8);
  CHECK(verify.success_rate >= 0.8);
  CHECK(verify.false_claim_rate <= 0.1);
}

TEST_CASE("baselines on the toy door: GT state reward GAIfO and Manual IRF") {
  lirf::Rng ev(99);
  World env;
  {
    lirf::Rng rng(1);
    TaskSac sac(toy_sac(), rng);
    lirf::GroundTruthReward gt;
    lirf::train(env, sac, gt, 10'000, rng);
    const double rate = lirf::evaluate(env, sac, 200, ev).success_rate;
    MESSAGE("GT state reward, 10k steps: success " << rate);
    CHECK(rate >= 0.8);  // the oracle: the toy is learnable in this budget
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
    // One seed is not a claim here: Manual-IRF LIRF ends anywhere in 0.4-1.0 on this toy (seeds
    // 1-6: 0.41, 0.57, 0.43, 1.0, 1.0, 1.0; VICE 0 on all). Four seeds, each must beat VICE.
    using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;  // pull, gently, three times
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      lirf::LirfPipeline<World, TaskSac, lirf::Vice<Net>, Manual> manual(env, toy_config(seed), Manual{Vec<1>(0.7f)});
      manual.run();
      const double vice = lirf::evaluate(env, manual.initial_task_policy(), 200, ev).success_rate;
      const double rate = lirf::evaluate(env, manual.task_policy(), 200, ev).success_rate;
      MESSAGE("Manual IRF, seed " << seed << ": VICE " << vice << ", LIRF " << rate);
      CHECK(rate >= vice + 0.25);
      sum += rate;
    }
    CHECK(sum / 4 >= 0.5);
  }
}
