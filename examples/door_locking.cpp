// door_locking: the paper's main experiment on the bundled Bullet door, end to end.
//   1. VICE: a single-frame classifier D and a first task policy pi_T^0 from 110 locked doors
//   2. negatives: the final states of pi_T^0's rollouts
//   3. IRF: a probe policy pi_R that pulls the door so that D(o*) tells locked from not
//   4. LIRF: the task policy, from scratch, against D(o_t) + lambda D* at the last step, while
//      a copy of pi_R keeps learning on its outcomes (irf_refresh.hpp)
// then evaluates VICE, LIRF, LIRF+Verify (and, with --gt, the GT-state baseline) over 100 episodes.
// The task policy also sees the time left (TimeFeature), so that the reward Eq. 2 pays at T is
// Markov; the probe does not (ProbeClock::none). D* is the least D over pi_R's frames.
// LIRF+Verify claims success when D* > 0.5 (Alg. 2); the table also gives it, and the IRF
// accuracy, at a threshold calibrated on pi_R's outcomes from P and N (no ground truth;
// threshold.hpp).
// A checkpoint is written after every stage; a second run resumes after the last finished one.
//
//   door_locking [--seed N] [--out DIR] [--fresh] [--redo STAGE] [--gt] [--scale F] [--verdict V]
//                [--start S] [--threads N] [--retries K] [--correlation B] [--octaves K]
//                [--no-refresh-warm-up] [--batch B] [--frames F]
//   --redo STAGE runs STAGE (vice, negatives, irf, lirf) and those after it again, keeping
//   the checkpoint's earlier stages (e.g. --redo lirf after changing stage 4's settings).
//   --gt also trains the GT-state baseline (the same task budget again, about one stage 4 more).
//   --scale multiplies every training budget (0.1 for a smoke run).
//   --verdict least (default) or final: D* is the least D(o_t) over pi_R's frames, or D(o*) as
//   in the paper (irf.hpp), for Eq. 2, Verify and the IRF figures alike.
//   --start scratch (default) or fine-tune: stage 4's pi_T starts untrained or as a copy of
//   pi_T^0 (LirfStart).
//   --threads 2 (default) or 1: threads per SAC update (SacConfig::threads); the numbers are
//   the same either way, 1 suits two runs side by side on two cores.
//   --retries K (default 0): Verify-aware training (TaskRewardConfig::retries): after a failed
//   verdict, up to K task episodes in a row continue from the world as it is, as Verify would.
//   --correlation B (default 0): stage 4's pi_T explores with AR(1) noise of lag-1 correlation B
//   within an episode (SacConfig::exploration_correlation); 0 is SAC's own.
//   --octaves K (default 0): stage 4's pi_T explores with pink-like noise, a sum of K AR(1)
//   processes one octave apart (SacConfig::exploration_octaves); excludes --correlation.
//   --no-refresh-warm-up: the refreshed copy of pi_R skips SAC's uniform-random warm-up steps
//   and learns as the trained pi_R from its first refresh step (IrfRefreshConfig::warm_up).
//   --batch B (default 128): stage 4's SAC minibatch; pi_T^0 and pi_R keep SAC's 256.
//   --frames F (2, the default, or 4): frames both policies see (History<DoorLock, F>). The
//   networks' shapes follow, so a checkpoint resumes only with the frames it was written with.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>

#include "lirf/envs/bullet/door.hpp"
#include "lirf/io/csv.hpp"
#include "lirf/io/parse.hpp"
#include "lirf/io/progress.hpp"
#include "lirf/lirf.hpp"

namespace {

// Both policies see the last `Frames` frames (--frames; 2 by default); the task policy also the
// time left, the probe not.
template <int Frames>
using WorldOf = lirf::TimeFeature<lirf::History<lirf::envs::DoorLock, Frames>, lirf::ProbeClock::none>;

struct Options {
  std::uint64_t seed = 1;
  std::filesystem::path out = "door_locking_out";
  bool fresh = false, gt = false;
  lirf::Stage redo = lirf::Stage::none;  // none: resume after the last finished stage
  double scale = 1.0;
  lirf::IrfVerdict verdict = lirf::IrfVerdict::least;
  lirf::LirfStart start = lirf::LirfStart::from_scratch;
  int threads = 2;
  int retries = 0;
  double correlation = 0;
  int octaves = 0;
  bool refresh_warm_up = true;
  int batch = 128;
  int frames = 2;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw lirf::Error("door_locking", "option needs a value", a);
      return argv[++i];
    };
    auto number = [&]<class T>(T& out) { out = lirf::parse_number<T>(value(), "door_locking", a); };
    if (a == "--seed") number(o.seed);
    else if (a == "--out") o.out = value();
    else if (a == "--fresh") o.fresh = true;
    else if (a == "--redo") {
      const std::string s = value();
      const lirf::Stage all[] = {lirf::Stage::vice, lirf::Stage::negatives, lirf::Stage::irf, lirf::Stage::lirf};
      bool known = false;
      for (lirf::Stage k : all)
        if (s == lirf::stage_name(k)) o.redo = k, known = true;
      if (!known) throw lirf::Error("door_locking", "--redo needs vice, negatives, irf or lirf", s);
    }
    else if (a == "--gt") o.gt = true;
    else if (a == "--scale") number(o.scale);
    else if (a == "--verdict") {
      const std::string v = value();
      if (v == "least") o.verdict = lirf::IrfVerdict::least;
      else if (v == "final") o.verdict = lirf::IrfVerdict::final_frame;
      else throw lirf::Error("door_locking", "--verdict needs least or final", v);
    }
    else if (a == "--start") {
      const std::string v = value();
      if (v == "scratch") o.start = lirf::LirfStart::from_scratch;
      else if (v == "fine-tune") o.start = lirf::LirfStart::fine_tune;
      else throw lirf::Error("door_locking", "--start needs scratch or fine-tune", v);
    }
    else if (a == "--threads") number(o.threads);
    else if (a == "--retries") number(o.retries);
    else if (a == "--correlation") number(o.correlation);
    else if (a == "--octaves") number(o.octaves);
    else if (a == "--no-refresh-warm-up") o.refresh_warm_up = false;
    else if (a == "--batch") number(o.batch);
    else if (a == "--frames") number(o.frames);
    else throw lirf::Error("door_locking", "unknown option", a);
  }
  lirf::require(o.scale > 0 && std::isfinite(o.scale), "door_locking", "--scale must be > 0", o.scale);
  lirf::require(o.frames == 2 || o.frames == 4, "door_locking", "--frames must be 2 or 4", o.frames);
  return o;
}

long scaled(long steps, double scale) { return std::max(1L, static_cast<long>(std::lround(steps * scale))); }

lirf::LirfPipelineConfig config(const Options& o) {
  lirf::LirfPipelineConfig c;
  c.seed = o.seed;
  c.positives = 110;  // the paper's door used 110 actionable positives
  c.vice_steps = scaled(60'000, o.scale);
  c.negatives = 200;
  // N from pi_T^0's mode (it closes the door: pi_R learns to pull) and its samples (mostly open
  // doors: pi_R learns not to shut them, or LIRF would learn to leave doors open for it to shut).
  c.negative_rollouts = lirf::NegativeRollouts::mixed;
  c.irf_steps = scaled(40'000, o.scale);  // 800 probe episodes
  // Stage 4 is most of the run. Whether pi_T finds the latch turn is largely a matter of steps,
  // so it gets many of them at half SAC's batch, for about the time fewer steps at the full
  // batch took (docs/results/door_locking.md, section "Stage 4 budget and batch").
  c.lirf_steps = scaled(800'000, o.scale);
  // pi_T starts from scratch (fine-tuned, it lost pi_T^0's door closing), and a copy of pi_R
  // keeps learning on pi_T's outcomes so that pi_T cannot settle on states the stage-3 pi_R
  // misjudges (irf_refresh.hpp; docs/results/door_locking.md, sections "From scratch or
  // fine-tuned" and "IRF refresh").
  c.start = o.start;
  // D* is the least D over the probe's frames unless --verdict final (the paper's D(o*)): a
  // learned pi_R sometimes pulls an unlocked door open and pushes it shut again.
  c.task_reward.judge.verdict = o.verdict;
  c.task_reward.retries = o.retries;
  c.irf_refresh.every = 10;   // task episodes between refreshes
  c.irf_refresh.steps = 100;  // two probe episodes each: 0.2 probe steps per task step
  c.irf_refresh.recent = 200;
  c.irf_refresh.warm_up = o.refresh_warm_up;
  c.task.buffer_size = std::max(c.vice_steps, c.lirf_steps);
  c.task.threads = c.probe.threads = o.threads;  // bit-identical results either way
  c.task.learning_starts = 1000;
  // Stage 4's SAC (c.lirf_task): pi_T^0's with a batch of 128 (--batch). Half the batch halves
  // the update, which is most of stage 4, and seeds that had not found the turn at the full
  // batch found it with the smaller one (docs/results/door_locking.md, section "Stage 4 budget
  // and batch"). --correlation B or --octaves K give it AR(1) or pink-like exploration noise
  // (SacConfig::exploration_correlation, _octaves); each taught some seeds and cost others, so
  // the default stays SAC's noise (same document, section "Exploration noise").
  c.lirf_task = c.task;
  c.lirf_task->batch_size = o.batch;
  c.lirf_task->exploration_correlation = o.correlation;
  c.lirf_task->exploration_octaves = o.octaves;
  c.probe.buffer_size = c.irf_steps;
  c.probe.learning_starts = 1000;
  return c;
}

// Where pi_T leaves the door (ground truth, evaluation only). The knob looks the same every 90°,
// so a latch a quarter turn before the window (or past it) looks locked to pi_T: the counts by
// quarter say whether it failed to close the door or did not know how far it had turned. They
// are taken at the end of the LIRF evaluation's own episodes, so `locked` is its success count.
struct LatchOutcomes {
  int locked = 0, open = 0;
  int quarter[5] = {};  // closed, not locked: latch nearest -180°, -90°, 0° (window's edge), 90°, 180°

  template <class World>
  void operator()(const World& world, const lirf::EvaluationEpisode&) {
    const auto& door = world.base().base();
    if (door.locked()) ++locked;
    else if (!door.door_closed()) ++open;
    else ++quarter[2 + static_cast<int>(std::lround(door.latch_angle() / (std::numbers::pi / 2)))];
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int Frames>
int run(const Options& opt) {
  using World = WorldOf<Frames>;
  using Pipeline = lirf::LirfPipeline<World>;
  std::filesystem::create_directories(opt.out);
  const auto ckpt = opt.out / "door_locking.ckpt";
  const auto t0 = std::chrono::steady_clock::now();

  World world;
  const lirf::LirfPipelineConfig cfg = config(opt);
  Pipeline lirf(world, cfg);
  if (!opt.fresh && std::filesystem::exists(ckpt)) {
    // --redo X keeps the stages before X.
    const auto keep = opt.redo == lirf::Stage::none ? lirf::Stage::lirf
                                                     : static_cast<lirf::Stage>(static_cast<int>(opt.redo) - 1);
    lirf.load(ckpt, keep);
    std::fprintf(stderr, "resumed from %s after stage '%s'\n", ckpt.c_str(), lirf::stage_name(lirf.stages_done()));
  }

  // Learning curves and a progress line; both read only what the learner was paid.
  lirf::CsvWriter curve(opt.out / "curves.csv", {"stage", "episode", "step", "return"});
  lirf::Progress progress("vice", cfg.vice_steps);
  lirf::Stage shown = lirf::Stage::none;
  double recent = 0;
  lirf.on_episode([&](lirf::Stage s, const lirf::EpisodeInfo& e) {
    if (s != shown) {
      if (shown != lirf::Stage::none) progress.finish();
      const long total = s == lirf::Stage::vice ? cfg.vice_steps : s == lirf::Stage::irf ? cfg.irf_steps : cfg.lirf_steps;
      progress = lirf::Progress(lirf::stage_name(s), total);
      shown = s;
      recent = e.ret;
    }
    recent = 0.9 * recent + 0.1 * e.ret;
    curve.row(static_cast<double>(static_cast<int>(s)), static_cast<double>(e.episode), static_cast<double>(e.step), e.ret);
    progress.update(e.step, {{"return", recent}, {"episode", static_cast<double>(e.episode)}});
  });
  lirf.run(ckpt);
  if (shown != lirf::Stage::none) progress.finish();
  const double train_seconds = seconds_since(t0);

  // ---- Evaluation: ground truth from here on ------------------------------------------------
  const int episodes = 100;
  lirf::Rng eval_rng(opt.seed + 7777);
  World eval_world;
  const auto vice = lirf::evaluate(eval_world, lirf.initial_task_policy(), episodes, eval_rng);
  LatchOutcomes latch;
  const auto plain =
      lirf::evaluate(eval_world, lirf.task_policy(), episodes, eval_rng, true, std::ref(latch));
  lirf::Rng verify_rng = eval_rng;  // the calibrated Verify below starts from the same draws
  lirf::VerifyConfig at_half;
  at_half.judge = cfg.task_reward.judge;
  const auto verify = lirf::evaluate_verify(eval_world, lirf.task_policy(), lirf.probe_policy(), lirf.classifier(),
                                            episodes, eval_rng, at_half);
  // IRF accuracy on fresh examples: new locked doors and new pi_T^0 outcomes, balanced.
  auto examples = lirf::draw_positives(eval_world, episodes, eval_rng);
  const auto fresh_negatives =
      lirf::collect_negatives(eval_world, lirf.initial_task_policy(), episodes, eval_rng, cfg.negative_rollouts);
  examples.insert(examples.end(), fresh_negatives.begin(), fresh_negatives.end());
  const auto irf =
      lirf::evaluate_irf(eval_world, lirf.probe_policy(), lirf.classifier(), examples, eval_rng, cfg.task_reward.judge);
  const auto passive = lirf::evaluate_single_frame(eval_world, lirf.classifier(), examples);

  // The verdict threshold calibrated on pi_R's outcomes from P and N (no ground truth;
  // threshold.hpp): D sits near 0.5 on closed doors, so at 0.5 locked doors can read as
  // failures (docs/results/door_locking.md, section "Calibrated threshold").
  lirf::Rng calibration_rng(opt.seed + 6666);
  const lirf::JudgeCalibration tau = lirf.calibrate_threshold(calibration_rng);
  lirf::VerifyConfig calibrated = at_half;
  calibrated.judge = tau.judge;
  const auto verify_tau = lirf::evaluate_verify(eval_world, lirf.task_policy(), lirf.probe_policy(),
                                                lirf.classifier(), episodes, verify_rng, calibrated);
  lirf::Rng irf_tau_rng(opt.seed + 5555);
  const auto irf_tau =
      lirf::evaluate_irf(eval_world, lirf.probe_policy(), lirf.classifier(), examples, irf_tau_rng, tau.judge);

  std::fprintf(stderr,
               "[eval] VICE %.3f  LIRF %.3f  LIRF+Verify %.3f (at %.3f: %.3f)  IRF accuracy %.3f (at %.3f: %.3f; "
               "single frame %.3f)\n",
               vice.success_rate, plain.success_rate, verify.success_rate, tau.judge.threshold, verify_tau.success_rate,
               irf.accuracy, tau.judge.threshold, irf_tau.accuracy, passive.accuracy);

  double gt_success = NAN;
  if (opt.gt) {
    // GT-state baseline: same observations and SAC, sparse ground-truth success reward.
    std::fprintf(stderr, "[gt-state] training %ld steps\n", cfg.lirf_steps + cfg.vice_steps);
    lirf::Rng gt_rng(opt.seed + 99);
    World gt_world;
    lirf::DefaultTaskSac<World> gt_agent(cfg.stage4_task(), gt_rng);  // LIRF's pi_T's SAC
    lirf::GroundTruthReward gt_reward;
    lirf::Progress gt_progress("gt-state", cfg.lirf_steps + cfg.vice_steps);
    lirf::train(gt_world, gt_agent, gt_reward, cfg.lirf_steps + cfg.vice_steps, gt_rng,
                [&](const lirf::EpisodeInfo& e) { gt_progress.update(e.step, {{"return", e.ret}}); });
    gt_progress.finish();
    gt_success = lirf::evaluate(eval_world, gt_agent, episodes, eval_rng).success_rate;
  }

  // pi_R as stage 3 left it, on the same examples, when stage 4 refreshed a copy of it.
  const bool refreshed = cfg.irf_refresh.enabled();
  lirf::IrfEvaluation irf3;
  if (refreshed) {
    lirf::Rng irf3_rng(opt.seed + 8888);
    irf3 = lirf::evaluate_irf(eval_world, lirf.stage3_probe_policy(), lirf.classifier(), examples, irf3_rng,
                              cfg.task_reward.judge);
  }

  const double total_seconds = seconds_since(t0);
  std::string table;
  char line[512];
  table += "| method | success (" + std::to_string(episodes) + " episodes) |\n|---|---|\n";
  std::snprintf(line, sizeof line,
                "| VICE | %.3f |\n| LIRF | %.3f |\n| LIRF+Verify | %.3f (mean %.2f iterations, false claims %.2f) |\n"
                "| LIRF+Verify, calibrated D(o*) > %.3f | %.3f (mean %.2f iterations, false claims %.2f) |\n",
                vice.success_rate, plain.success_rate, verify.success_rate, verify.mean_iterations,
                verify.false_claim_rate, tau.judge.threshold, verify_tau.success_rate, verify_tau.mean_iterations,
                verify_tau.false_claim_rate);
  table += line;
  // The paper's Fig. 6: success had the budget been k perform-verify iterations.
  auto by_budget = [&](const char* name, const lirf::VerifyEvaluation& ev) {
    std::string row = std::string("| ") + name + " with at most k iterations, k = 1…" +
                      std::to_string(ev.success_by_budget.size()) + " |";
    for (double s : ev.success_by_budget) {
      std::snprintf(line, sizeof line, " %.2f", s);
      row += line;
    }
    table += row + " |\n";
  };
  by_budget("LIRF+Verify", verify);
  by_budget("LIRF+Verify, calibrated,", verify_tau);
  std::snprintf(line, sizeof line,
                "| LIRF, where pi_T leaves the door (the same %d episodes) | locked %d, open %d; closed with the latch "
                "a quarter short %d, at the window's edge %d, a quarter past %d, half a turn off %d |\n",
                episodes, latch.locked, latch.open, latch.quarter[3], latch.quarter[2], latch.quarter[1],
                latch.quarter[0] + latch.quarter[4]);
  table += line;
  if (opt.gt) {
    std::snprintf(line, sizeof line, "| GT-state reward | %.3f |\n", gt_success);
    table += line;
  }
  std::snprintf(line, sizeof line,
                "\n| IRF | accuracy %.3f (positives %.3f, negatives %.3f); single-frame D alone %.3f; "
                "positives destroyed by the probe %d/%d |\n",
                irf.accuracy, irf.positive_accuracy, irf.negative_accuracy, passive.accuracy, irf.positives_destroyed,
                irf.positives);
  table += line;
  std::snprintf(line, sizeof line,
                "| IRF at the calibrated threshold %.3f | accuracy %.3f (positives %.3f, negatives %.3f); "
                "on P and N, where it was chosen: %.3f of P above, %.3f of N at or below |\n",
                tau.judge.threshold, irf_tau.accuracy, irf_tau.positive_accuracy, irf_tau.negative_accuracy,
                tau.positive_rate, tau.negative_rate);
  table += line;
  if (refreshed) {
    std::snprintf(line, sizeof line,
                  "| IRF before stage 4 refreshed it | accuracy %.3f (positives %.3f, negatives %.3f); "
                  "%ld refreshes, %ld probe episodes, on %ld task outcomes |\n",
                  irf3.accuracy, irf3.positive_accuracy, irf3.negative_accuracy, lirf.refresh_stats().refreshes,
                  lirf.refresh_stats().probe_episodes, lirf.refresh_stats().outcomes);
    table += line;
  }
  std::snprintf(line, sizeof line, "\ntraining %.0f s, total %.0f s, seed %llu\n", train_seconds, total_seconds,
                static_cast<unsigned long long>(opt.seed));
  table += line;
  std::printf("%s", table.c_str());
  if (FILE* f = std::fopen((opt.out / "results.md").c_str(), "w")) {
    std::fputs(table.c_str(), f);
    std::fclose(f);
  }
  std::printf(
      "door_locking vice=%.3f lirf=%.3f lirf_verify=%.3f irf_accuracy=%.3f gt_state=%.3f threshold=%.3f "
      "lirf_verify_calibrated=%.3f irf_accuracy_calibrated=%.3f seconds=%.0f\n",
      vice.success_rate, plain.success_rate, verify.success_rate, irf.accuracy, gt_success, tau.judge.threshold,
      verify_tau.success_rate, irf_tau.accuracy, total_seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options opt = parse(argc, argv);
  return opt.frames == 4 ? run<4>(opt) : run<2>(opt);
} catch (const lirf::Error& e) {
  // Its own errors already name the program.
  std::fprintf(stderr, "%s%s\n", e.where() == "door_locking" ? "" : "door_locking: ", e.what());
  return 1;
}
