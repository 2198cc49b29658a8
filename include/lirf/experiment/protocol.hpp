#pragma once
// run_experiment<Task>(options): the paper's protocol for one world, as a library component.
// It runs Algorithm 1 (LirfPipeline: VICE, negatives, IRF, LIRF, resumable per stage), the
// baselines the task supports, and the evaluations of Tables 1 and 2 and Fig. 6:
//   - VICE, LIRF and LIRF+Verify over `episodes` episodes each (ground truth read only here);
//   - LIRF+Verify again at the threshold calibrated on pi_R's outcomes from P and N, and once
//     more with D Platt-calibrated on those outcomes, at the judge's own threshold;
//   - IRF accuracy on fresh balanced examples (new positives, new pi_T^0 outcomes), at the
//     judge's threshold, the calibrated one and with D Platt-calibrated, and the single-frame D
//     on the same examples;
//   - success by the verify budget k = 1 ... max_iterations;
//   - the positives IRF training consumed;
//   - optionally GAIfO (task has an Expert), Manual IRF (task has a ScriptedProbe), GT-state,
//     and a lambda ablation (stage 4 again per lambda on the same D, N and pi_R).
// It writes a run directory (results.md, results.json, curves.csv, times.json, the
// checkpoint) and returns the figures as ExperimentResults.
//
// A task is a small struct (see docs/experiment.md and examples/valve_screwing.cpp):
//   struct MyTask {
//     using Pipeline = lirf::LirfPipeline<MyWorld>;          // world and agents
//     static constexpr const char* name = "my_task";
//     static Pipeline::Config config(const ExperimentOptions&);  // budgets at options.scale
//     // optional:
//     using Expert = ...;          // WorldExpert for GAIfO's demonstrations
//     using GaifoWorld = ...;      // the world GAIfO trains in (e.g. frames without weights)
//     using GaifoNet = ...;        // GAIfO's discriminator network on frame pairs
//     using ScriptedProbe = ...;   // a fixed pi_R: the Manual IRF baseline
//     static ScriptedProbe make_scripted_probe(const ExperimentOptions&);  // if it needs building
//     using Outcomes = ...;        // counts where pi_T leaves the world (evaluation only)
//     static std::vector<World::State> aliased_negatives(World&, Rng&, int n);  // failures that
//                                  // look like successes: IRF accuracy on the pairs that matter
//   };
//
// Streams: the pipeline derives its own from the seed; every evaluation and baseline draws from
// a stream of its own (derive_seed), so enabling a baseline changes no other figure.
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/experiment/results.hpp"
#include "lirf/experiment/replays.hpp"
#include "lirf/io/config_setting.hpp"
#include "lirf/io/csv.hpp"
#include "lirf/io/progress.hpp"
#include "lirf/io/text_file.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/reward/gaifo.hpp"
#include "lirf/reward/gt_reward.hpp"
#include "lirf/reward/pipeline.hpp"
#include "lirf/reward/verify.hpp"
#include "lirf/rl/evaluate.hpp"

namespace lirf {

// What a run of the protocol does beyond the task's own configuration.
struct ExperimentOptions {
  std::uint64_t seed = 1;
  std::filesystem::path out;  // the run directory; empty: nothing is written, nothing resumed
  bool fresh = false;         // ignore an existing checkpoint in `out`
  Stage redo = Stage::none;   // run this stage and the later ones again (none: resume)
  Stage until = Stage::lirf;  // the last stage to run; what needs a later one is not evaluated
  double scale = 1;           // multiplies every training budget (the task applies it)
  int threads = 2;            // threads per SAC update: the results are the same either way
  int episodes = 100;         // evaluation episodes per method
  bool gt_state = false, gaifo = false, manual_irf = false;  // baselines to run
  // When the GT-state baseline is paid: every step that ends in success (the default), or only
  // at the episode's last step, as Eq. 2 pays its interactive term.
  GroundTruthReward::When gt_reward = GroundTruthReward::When::every_step;
  std::vector<double> lambdas;  // lambda ablation: stage 4 again for each, on the same D, N, pi_R
  // Overrides of the task's own settings, for any world: Eq. 2's lambda and the verdict D*.
  std::optional<double> lambda;
  std::optional<IrfVerdict> verdict;
  // Any other field of the task's config, by its record key (`--set lirf_task.train_freq=2`;
  // io/config_setting.hpp), applied after everything above, in the order given. A value is taken
  // as it is: a budget set here is not multiplied by `scale`.
  std::vector<std::pair<std::string, std::string>> settings;
  std::string commit = "unknown";  // recorded in results.json

  void validate() const {
    const char* w = "ExperimentOptions";
    require(std::isfinite(scale) && scale > 0 && scale <= 100, w, "scale must be in (0, 100]", scale);
    require(threads == 1 || threads == 2, w, "threads must be 1 or 2", threads);
    require(until != Stage::none, w, "until must be a stage (vice, negatives, irf or lirf)", stage_name(until));
    require(lambdas.empty() || until == Stage::lirf, w, "a lambda ablation needs stage 3 done and runs stage 4",
            stage_name(until));
    require(episodes > 0 && episodes <= 100'000, w, "episodes must be in [1, 100000]", episodes);
    require(gt_state || gt_reward == GroundTruthReward::When::every_step, w,
            "gt_reward (--gt-reward) applies to the GT-state baseline: turn it on (gt_state, --gt)", "last_step");
    if (lambda) require(std::isfinite(*lambda) && *lambda >= 0, w, "lambda must be finite and >= 0", *lambda);
    for (double l : lambdas) require(std::isfinite(l) && l >= 0, w, "every lambda must be finite and >= 0", l);
    require(lambdas.empty() || !out.empty(), w, "a lambda ablation needs a run directory (out)", lambdas.size());
    for (const auto& [key, value] : settings) {
      if (key.empty() || key.find_first_of("=\n\r") != std::string::npos)
        throw Error(w, "a setting's key must be non-empty and hold no '=' or line break", key);
      if (key == "seed") throw Error(w, "the seed is set by the seed option (--seed), not as a setting", value);
    }
  }
};

// A training budget at `scale`: at least one step, and refused if it would not fit a long.
inline long scaled(long steps, double scale) {
  const double s = std::round(static_cast<double>(steps) * scale);
  require(std::isfinite(s) && s < 9.0e15, "scaled", "the scaled budget is too large", s);
  return std::max(1L, static_cast<long>(s));
}

template <class T>
concept ExperimentTask = requires(const ExperimentOptions& o) {
  typename T::Pipeline;
  typename T::Pipeline::World;
  requires InteractiveEnvironment<typename T::Pipeline::World>;
  requires std::default_initializable<typename T::Pipeline::World>;
  { T::name } -> std::convertible_to<std::string_view>;
  { T::config(o) } -> std::same_as<typename T::Pipeline::Config>;
};

namespace experiment_detail {
template <class T> struct gaifo_world { using type = typename T::Pipeline::World; };
template <class T> requires requires { typename T::GaifoWorld; }
struct gaifo_world<T> { using type = typename T::GaifoWorld; };

template <class World> using DefaultGaifoNet = Mlp<2 * dim_v<FrameOf<World>>, 128, 128, 128, 1>;
template <class T, class World> struct gaifo_net { using type = DefaultGaifoNet<World>; };
template <class T, class World> requires requires { typename T::GaifoNet; }
struct gaifo_net<T, World> { using type = typename T::GaifoNet; };

struct NoOutcomes {
  template <class W> void operator()(const W&, const EvaluationEpisode&) {}
  std::string markdown() const { return {}; }
};
template <class T> struct outcomes { using type = NoOutcomes; };
template <class T> requires requires { typename T::Outcomes; }
struct outcomes<T> { using type = typename T::Outcomes; };

// Curve rows carry a stage code: 1-4 the pipeline's stages, then the baselines, then one per
// lambda of the ablation (docs/experiment.md).
inline constexpr int gt_code = 5, gaifo_code = 6, manual_irf_code = 7, lambda_code = 10;

// A resumed run keeps the curve rows of the stages it keeps and drops the rest (the stage that
// was cut short, and every baseline: they run again), so no row is lost or written twice. A row
// cut short by a kill (no line end) is dropped with them.
inline void keep_curve_rows(const std::filesystem::path& path, int last_kept_stage) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  std::istringstream in(read_text_file(path));
  std::string kept, line;
  bool header = true;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no '\n' after it: torn
    if (header) {
      kept += line + "\n";
      header = false;
      continue;
    }
    const int stage = std::atoi(line.c_str());
    if (stage >= 1 && stage <= last_kept_stage) kept += line + "\n";
  }
  write_text_file(path, kept);
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A progress line per stage on stderr, fed by the training loops' episode callbacks.
class StageProgress {
 public:
  void update(const std::string& stage, long total, const EpisodeInfo& e) {
    if (stage != shown_) {
      finish();
      progress_.emplace(stage, std::max(1L, total));
      shown_ = stage;
      recent_ = e.ret;
    }
    recent_ = 0.9 * recent_ + 0.1 * e.ret;
    progress_->update(e.step, {{"return", recent_}, {"episode", static_cast<double>(e.episode)}});
  }
  void finish() {
    if (progress_) progress_->finish();
    progress_.reset();
    shown_.clear();
  }

 private:
  std::optional<Progress> progress_;
  std::string shown_;
  double recent_ = 0;
};

template <class Cfg>
std::vector<std::pair<std::string, std::string>> describe(const Cfg& c, const ExperimentOptions& o) {
  std::vector<std::pair<std::string, std::string>> d;
  auto put = [&](const char* k, const auto& v) { d.emplace_back(k, to_text(v)); };
  put("seed", c.seed);
  put("scale", o.scale);
  put("positives", c.positives);
  put("vice_steps", c.vice_steps);
  put("negatives", c.negatives);
  put("negative_rollouts", static_cast<int>(c.negative_rollouts));
  put("irf_steps", c.irf_steps);
  put("replace_destroyed_positives", c.replace_destroyed_positives);
  put("lirf_steps", c.lirf_steps);
  put("start", c.start == LirfStart::fine_tune ? "fine_tune" : "from_scratch");
  put("lambda", c.task_reward.lambda);
  put("verdict", c.task_reward.judge.verdict == IrfVerdict::least ? "least" : "final");
  put("threshold", c.task_reward.judge.threshold);
  put("retries", c.task_reward.retries);
  put("irf_refresh.every", c.irf_refresh.every);
  put("irf_refresh.steps", c.irf_refresh.steps);
  put("irf_refresh.recent", c.irf_refresh.recent);
  put("irf_refresh.warm_up", c.irf_refresh.warm_up);
  put("irf_refresh.reperformed_outcomes", c.irf_refresh.reperformed_outcomes);
  if constexpr (requires { c.task.batch_size; c.probe.batch_size; }) {
    put("task.batch_size", c.task.batch_size);
    put("lirf_task.batch_size", c.stage4_task().batch_size);
    put("probe.batch_size", c.probe.batch_size);
    put("task.buffer_size", c.task.buffer_size);
    put("probe.buffer_size", c.probe.buffer_size);
  }
  put("episodes", o.episodes);
  if (o.gt_state) put("gt_reward", o.gt_reward == GroundTruthReward::When::last_step ? "last_step" : "every_step");
  for (const auto& [key, value] : o.settings) d.emplace_back("set." + key, value);
  return d;
}
}  // namespace experiment_detail

// The config a run of Task with these options trains with: the task's own for the options
// (budgets at opt.scale), then the seed, --lambda, --verdict, --threads and the settings.
// Puts a new stage-4 agent where the pipeline's own stage 4 starts: pi_T^0's copy when the
// config fine-tunes (LirfStart::fine_tune), untrained otherwise. Manual IRF starts from it, so it
// differs from LIRF in its probe alone (a Manual IRF from scratch on a fine-tuned task, such as
// the valve's, would also lack the gait pi_T^0 found in VICE).
template <class Pipeline>
void start_as_stage4(Pipeline& p, const typename Pipeline::Config& cfg, typename Pipeline::TaskAgentType& agent) {
  if (cfg.start == LirfStart::fine_tune) copy_learner(p.initial_task_policy(), agent);
}

template <ExperimentTask Task>
typename Task::Pipeline::Config experiment_config(const ExperimentOptions& opt) {
  opt.validate();
  typename Task::Pipeline::Config cfg = Task::config(opt);
  cfg.seed = opt.seed;
  if (opt.lambda) cfg.task_reward.lambda = *opt.lambda;
  if (opt.verdict) cfg.task_reward.judge.verdict = *opt.verdict;
  if constexpr (requires { cfg.task.threads; cfg.probe.threads; }) {
    cfg.task.threads = cfg.probe.threads = opt.threads;
    if (cfg.lirf_task) cfg.lirf_task->threads = opt.threads;
  }
  for (const auto& [key, value] : opt.settings) set_config_field(cfg, key, value, "--set");
  cfg.validate();
  return cfg;
}

template <ExperimentTask Task>
ExperimentResults run_experiment(const ExperimentOptions& opt) {
  using namespace experiment_detail;
  using Pipeline = typename Task::Pipeline;
  using World = typename Pipeline::World;
  using Config = typename Pipeline::Config;
  opt.validate();
  const std::string name(Task::name);
  const auto t0 = std::chrono::steady_clock::now();

  const Config cfg = experiment_config<Task>(opt);
  const bool writes = !opt.out.empty();
  const std::filesystem::path ckpt = writes ? opt.out / (name + ".ckpt") : std::filesystem::path();
  if (writes) {
    std::error_code ec;
    std::filesystem::create_directories(opt.out, ec);
    if (ec || !std::filesystem::is_directory(opt.out))
      throw Error(name, "cannot make the run directory " + opt.out.string(), ec ? ec.message() : "not a directory");
  }

  World world;
  Pipeline lirf(world, cfg);
  if (writes && !opt.fresh && std::filesystem::exists(ckpt)) {
    const Stage keep = opt.redo == Stage::none ? Stage::lirf : static_cast<Stage>(static_cast<int>(opt.redo) - 1);
    lirf.load(ckpt, keep);
    std::fprintf(stderr, "resumed from %s after stage '%s'\n", ckpt.c_str(), stage_name(lirf.stages_done()));
  }

  std::optional<CsvWriter> curve;
  if (writes) {
    const auto path = opt.out / "curves.csv";
    if (lirf.stages_done() == Stage::none) {
      curve.emplace(path, std::vector<std::string>{"stage", "episode", "step", "return"});
    } else {
      keep_curve_rows(path, static_cast<int>(lirf.stages_done()));
      curve.emplace(path, std::vector<std::string>{"stage", "episode", "step", "return"}, CsvMode::append);
    }
  }
  StageProgress progress;
  auto log = [&](int code, const std::string& stage, long total) {
    return [&, code, stage, total](const EpisodeInfo& e) {
      if (curve) curve->row(code, static_cast<long>(e.episode), static_cast<long>(e.step), e.ret);
      progress.update(stage, total, e);
    };
  };
  lirf.on_episode([&](Stage s, const EpisodeInfo& e) {
    const long total = s == Stage::vice ? cfg.vice_steps : s == Stage::irf ? cfg.irf_steps : cfg.lirf_steps;
    log(static_cast<int>(s), stage_name(s), total)(e);
  });
  lirf.run(ckpt, opt.until);
  progress.finish();
  const Stage done = lirf.stages_done();

  ExperimentResults r;
  r.name = name;
  r.commit = opt.commit;
  r.seed = opt.seed;
  r.episodes = opt.episodes;
  r.config = describe(cfg, opt);
  r.positives = cfg.positives;
  r.irf_report = lirf.irf_report();
  r.refresh = lirf.refresh_stats();
  r.task_reward = lirf.task_reward_stats();
  r.train_seconds = seconds_since(t0);

  // ---- Evaluation: ground truth from here on ----------------------------------------------
  // The streams below (seed + 7777 and friends) are those door_locking has always used, so that
  // its figures for a seed stay what they were.
  const int episodes = opt.episodes;
  Rng eval_rng(opt.seed + 7777);
  World eval_world;
  r.vice = evaluate(eval_world, lirf.initial_task_policy(), episodes, eval_rng).success_rate;
  Rng verify_rng = eval_rng;
  VerifyConfig at_half;
  at_half.judge = cfg.task_reward.judge;
  r.verify.success_rate = r.verify_calibrated.success_rate = r.verify_platt.success_rate = NAN;  // "-" unless stage 4 ran
  r.irf.accuracy = r.irf_calibrated.accuracy = r.irf_platt.accuracy = NAN;  // "-" unless stage 3 ran
  r.calibration.scaling = {NAN, NAN};
  r.verify_judge_threshold = cfg.task_reward.judge.threshold;
  r.calibration.judge.threshold = Scalar(NAN);
  if (done >= Stage::lirf) {
    typename outcomes<Task>::type where_left;
    r.lirf = evaluate(eval_world, lirf.task_policy(), episodes, eval_rng, true, std::ref(where_left)).success_rate;
    r.outcomes = where_left.markdown();
    verify_rng = eval_rng;  // the calibrated Verify below starts from the same draws
    r.verify = evaluate_verify(eval_world, lirf.task_policy(), lirf.probe_policy(), lirf.classifier(), episodes,
                               eval_rng, at_half);
  }
  // IRF accuracy on fresh examples: new positives and new pi_T^0 outcomes, balanced.
  auto examples = draw_positives(eval_world, episodes, eval_rng);
  const auto fresh_negatives =
      collect_negatives(eval_world, lirf.initial_task_policy(), episodes, eval_rng, cfg.negative_rollouts);
  examples.insert(examples.end(), fresh_negatives.begin(), fresh_negatives.end());
  if (done >= Stage::irf)
    r.irf = evaluate_irf(eval_world, lirf.probe_policy(), lirf.classifier(), examples, eval_rng, cfg.task_reward.judge);
  r.single_frame = evaluate_single_frame(eval_world, lirf.classifier(), examples);

  if (done >= Stage::irf) {
    // The threshold calibrated on pi_R's outcomes from P and N (no ground truth; threshold.hpp).
    Rng calibration_rng(opt.seed + 6666);
    r.calibration = lirf.calibrate_threshold(calibration_rng);
    VerifyConfig calibrated = at_half;
    calibrated.judge = r.calibration.judge;
    // D Platt-calibrated on the same scores (verdict_calibration.hpp), judged at the configured
    // threshold; its Verify and IRF figures start from the same draws as the calibrated threshold's.
    const auto d_platt = lirf.calibrated_classifier(r.calibration);
    Rng platt_verify_rng = verify_rng;
    if (done >= Stage::lirf) {
      r.verify_calibrated = evaluate_verify(eval_world, lirf.task_policy(), lirf.probe_policy(), lirf.classifier(),
                                            episodes, verify_rng, calibrated);
      r.verify_platt = evaluate_verify(eval_world, lirf.task_policy(), lirf.probe_policy(), d_platt, episodes,
                                       platt_verify_rng, at_half);
    }
    Rng irf_tau_rng(opt.seed + 5555);
    Rng platt_irf_rng = irf_tau_rng;
    r.irf_calibrated =
        evaluate_irf(eval_world, lirf.probe_policy(), lirf.classifier(), examples, irf_tau_rng, r.calibration.judge);
    r.irf_platt = evaluate_irf(eval_world, lirf.probe_policy(), d_platt, examples, platt_irf_rng, cfg.task_reward.judge);
  }

  if constexpr (requires(World& w, Rng& g) {
                  { Task::aliased_negatives(w, g, 1) } -> std::same_as<std::vector<typename World::State>>;
                }) {
    // The hard case the paper is about: fresh positives against failures that look the same.
    Rng rng(derive_seed(opt.seed, "aliased/eval"));
    auto pairs = draw_positives(eval_world, episodes, rng);
    const auto alike = Task::aliased_negatives(eval_world, rng, episodes);
    pairs.insert(pairs.end(), alike.begin(), alike.end());
    r.single_frame_aliased = evaluate_single_frame(eval_world, lirf.classifier(), pairs);
    if (done >= Stage::irf)
      r.irf_aliased = evaluate_irf(eval_world, lirf.probe_policy(), lirf.classifier(), pairs, rng, cfg.task_reward.judge);
  }

  const long baseline_steps = cfg.vice_steps + cfg.lirf_steps;  // the task policy's whole budget in LIRF
  if (opt.gt_state) {
    // GT-state: the same observations and stage-4 SAC on the sparse ground-truth reward.
    Rng gt_rng(opt.seed + 99);
    World gt_world;
    typename Pipeline::TaskAgentType agent(cfg.stage4_task(), gt_rng);
    GroundTruthReward gt_reward{opt.gt_reward};
    train(gt_world, agent, gt_reward, baseline_steps, gt_rng, log(gt_code, "gt-state", baseline_steps));
    progress.finish();
    r.gt_state = evaluate(eval_world, agent, episodes, eval_rng).success_rate;
  }
  if (done >= Stage::lirf && (lirf.refresh_stats().refreshes > 0 || cfg.irf_refresh.enabled())) {
    Rng irf3_rng(opt.seed + 8888);
    r.irf_stage3 = evaluate_irf(eval_world, lirf.stage3_probe_policy(), lirf.classifier(), examples, irf3_rng,
                                cfg.task_reward.judge);
  }

  if constexpr (requires { typename Task::Expert; }) {
    if (opt.gaifo) {
      // GAIfO: as many demonstrations as IRF episodes that started from P (the paper's count).
      using GWorld = typename gaifo_world<Task>::type;
      using Net = typename gaifo_net<Task, GWorld>::type;
      Rng rng(derive_seed(opt.seed, "gaifo"));
      GWorld gworld;
      typename Task::Expert expert;
      Gaifo<Net> gaifo(GaifoConfig{}, rng);
      const int demos = static_cast<int>(std::max<long>(1, r.irf_report.positive_episodes));
      gaifo.collect_demonstrations(gworld, expert, demos, rng);
      r.gaifo_demonstrations = gaifo.demonstrations();
      typename Pipeline::TaskAgentType agent(cfg.stage4_task(), rng);
      train_gaifo(gworld, agent, gaifo, baseline_steps, rng, log(gaifo_code, "gaifo", baseline_steps));
      progress.finish();
      Rng eval(derive_seed(opt.seed, "gaifo/eval"));
      r.gaifo = evaluate(gworld, agent, episodes, eval).success_rate;
    }
  } else {
    if (opt.gaifo) throw Error(name, "GAIfO needs the task's Expert; this task has none", "--gaifo");
  }

  if constexpr (requires { typename Task::ScriptedProbe; }) {
    if (opt.manual_irf) {
      // Manual IRF: stage 4 with the hand-coded pi_R in place of the learned one, on stage 1's D.
      Rng rng(derive_seed(opt.seed, "manual_irf"));
      World mworld;
      // A task may build its probe (e.g. tune it); else it is default-constructed.
      typename Task::ScriptedProbe probe = [&] {
        if constexpr (requires { Task::make_scripted_probe(opt); }) return Task::make_scripted_probe(opt);
        else return typename Task::ScriptedProbe{};
      }();
      typename Pipeline::TaskAgentType agent(cfg.stage4_task(), rng);
      start_as_stage4(lirf, cfg, agent);
      train_lirf(mworld, agent, lirf.classifier(), probe, cfg.task_reward, cfg.lirf_steps, rng,
                 log(manual_irf_code, "manual-irf", cfg.lirf_steps));
      progress.finish();
      Rng eval(derive_seed(opt.seed, "manual_irf/eval"));
      r.manual_irf = evaluate(mworld, agent, episodes, eval).success_rate;
      r.manual_irf_verify = evaluate_verify(mworld, agent, probe, lirf.classifier(), episodes, eval, at_half).success_rate;
    }
  } else {
    if (opt.manual_irf) throw Error(name, "Manual IRF needs the task's ScriptedProbe; this task has none", "--manual-irf");
  }

  for (std::size_t i = 0; i < opt.lambdas.size(); ++i) {
    // Stage 4 again with another lambda on the checkpoint's D, N and pi_R; every lambda is
    // evaluated on the same episodes.
    Config c = cfg;
    c.task_reward.lambda = opt.lambdas[i];
    World w;
    Pipeline p(w, c);
    p.load(ckpt, Stage::irf);
    const std::string stage = "lirf lambda=" + to_text(opt.lambdas[i]);
    p.on_episode([&](Stage, const EpisodeInfo& e) { log(lambda_code + static_cast<int>(i), stage, c.lirf_steps)(e); });
    p.run_lirf();
    progress.finish();
    Rng eval(derive_seed(opt.seed, "lambda/eval"));
    World ew;
    ExperimentResults::LambdaRow row;
    row.lambda = opt.lambdas[i];
    row.lirf = evaluate(ew, p.task_policy(), episodes, eval).success_rate;
    row.lirf_verify = evaluate_verify(ew, p.task_policy(), p.probe_policy(), p.classifier(), episodes, eval, at_half)
                          .success_rate;
    r.lambda_ablation.push_back(row);
  }

  // Replay pages, last: new episodes on streams of their own, so no figure above changes.
  std::string replays;
  if (writes && done >= Stage::lirf)
    replays = write_experiment_replays<World>(opt.out, lirf.initial_task_policy(), lirf.task_policy(),
                                              lirf.probe_policy(), lirf.classifier(), at_half, opt.seed);

  r.total_seconds = seconds_since(t0);
  if (writes) {
    write_text_file(opt.out / "results.md", results_markdown(r) + replays);
    write_text_file(opt.out / "results.json", results_json(r));
    char times[160];
    std::snprintf(times, sizeof times, "{\"train_seconds\": %.1f, \"total_seconds\": %.1f}\n", r.train_seconds,
                  r.total_seconds);
    write_text_file(opt.out / "times.json", times);
  }
  return r;
}

}  // namespace lirf
