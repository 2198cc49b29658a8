#pragma once
// The whole of Alg. 1 as one type:
//   LirfPipeline<History<MiniDoor, 4>, Sac<12, 2>, Vice<Mlp<3, 64, 64, 1>>, Sac<4, 1>> pipeline(env, cfg);
//   pipeline.run("run.ckpt");   // VICE -> negatives -> IRF -> LIRF, checkpointing after each stage
// Each stage is also callable on its own (run_vice, run_negatives, run_irf, run_lirf), and each
// has a free function of its own (train_vice, collect_negatives, train_irf, train_lirf).
//
// The template parameters are checked against the concepts, so a wrong combination fails with
// the concept's name: the world must be an InteractiveEnvironment, the task agent a
// PipelineAgentFor the world (an Agent that is Configurable and Checkpointable,
// core/extension.hpp), the probe one for the probe view (or, for the Manual IRF baseline, a
// fixed Policy there), and Vice's classifier must judge the world's frame. Sac is one such
// agent; any other learner that meets the concepts takes its place.
//
// The configuration is BasicLirfPipelineConfig<TaskConfig, ProbeConfig>: the stages' settings
// and the two agents' own configurations. It is a template over the agents' Config types
// rather than over the agents, so that one configuration serves every pipeline whose agents
// share those types (LirfPipelineConfig, the SAC one, serves any world and network shapes), and
// a program can build it before it names the world. LirfPipeline<...>::Config names the exact
// type; a fixed probe has no configuration (NoConfig).
//
// Determinism and resuming. Every component and every stage draws from its own stream derived
// from cfg.seed, and nothing a stage needs lives outside what save() writes; so loading a
// checkpoint after stage k and running the rest gives bit-identical results to an
// uninterrupted run. (Mid-stage resumption would also need the SAC replay buffer and step count,
// which Sac does not expose for restoring.) That holds only under the configuration that
// produced the checkpoint, so each stage's is recorded with it and load() compares (see load).
//
// pi_T for stage 4 is a separate agent: with LirfStart::fine_tune it starts from pi_T^0's
// networks, optimiser moments and temperature (not its replay buffer: its stored rewards are
// VICE's); with LirfStart::from_scratch it starts untrained.
//
// cfg.irf_refresh (off by default) lets a copy of pi_R keep learning during stage 4 on P
// against N and pi_T's latest outcomes (irf_refresh.hpp); load(path, Stage::irf) re-runs stage 4
// of a finished checkpoint, e.g. with or without it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/version.hpp"
#include "lirf/io/config_record.hpp"
#include "lirf/reward/checkpointing.hpp"
#include "lirf/reward/irf.hpp"
#include "lirf/reward/irf_refresh.hpp"
#include "lirf/reward/task_reward.hpp"
#include "lirf/reward/negatives.hpp"
#include "lirf/reward/threshold.hpp"
#include "lirf/reward/vice.hpp"
#include "lirf/rl/loop.hpp"
#include "lirf/rl/sac.hpp"

namespace lirf {

enum class LirfStart { fine_tune, from_scratch };
enum class Stage : int { none = 0, vice = 1, negatives = 2, irf = 3, lirf = 4 };

inline const char* enum_name(LirfStart s) {
  switch (s) {
    case LirfStart::fine_tune: return "fine_tune";
    case LirfStart::from_scratch: return "from_scratch";
  }
  return "?";
}

inline const char* stage_name(Stage s) {
  switch (s) {
    case Stage::none: return "none";
    case Stage::vice: return "vice";
    case Stage::negatives: return "negatives";
    case Stage::irf: return "irf";
    case Stage::lirf: return "lirf";
  }
  return "?";
}

// The probe's configuration when the probe is a fixed policy: nothing to configure.
struct NoConfig {
  void validate() const {}
  template <class V>
  void visit_fields(V&&) const {}
};

// The stages' settings, whatever the agents.
struct LirfStageConfig {
  int positives = 100;               // |P|: actionable success examples from the user
  long vice_steps = 100'000;         // stage 1, environment steps
  ViceConfig vice;
  int negatives = 200;               // stage 2: rollouts of pi_T^0, |N|
  NegativeRollouts negative_rollouts = NegativeRollouts::sampled;  // see negatives.hpp
  long irf_steps = 20'000;           // stage 3, probe steps (paper: about 20k for every IRF)
  bool replace_destroyed_positives = false;  // ground-truth example keeping (IRF consumption count)
  long lirf_steps = 100'000;         // stage 4, environment steps
  TaskRewardConfig task_reward;      // Eq. 2 and its Judge
  IrfRefreshConfig irf_refresh;      // stage 4: pi_R keeps learning on pi_T's outcomes (off: every = 0)
  // Alg. 1 as printed fine-tunes pi_T^0, and so do the blocks and valve tasks; the door task
  // starts from scratch, which measured better there (docs/results/door_locking.md, section
  // "From scratch or fine-tuned"). A world-specific finding, so the default stays the paper's.
  LirfStart start = LirfStart::fine_tune;
  std::uint64_t seed = 1;

  void validate() const {
    const char* w = "LirfPipelineConfig";
    require(positives > 0, w, "positives must be positive", positives);
    require(vice_steps >= 0, w, "vice_steps must be >= 0", vice_steps);
    require(negatives > 0, w, "negatives must be positive", negatives);
    const int how = static_cast<int>(negative_rollouts);
    require(how >= 0 && how <= 2, w, "negative_rollouts must be a NegativeRollouts", how);
    require(irf_steps >= 0, w, "irf_steps must be >= 0", irf_steps);
    require(lirf_steps >= 0, w, "lirf_steps must be >= 0", lirf_steps);
    vice.validate();
    task_reward.validate();
    irf_refresh.validate();
  }

  // Every field with the stage whose result it shapes, for the record a checkpoint keeps of
  // each stage's configuration (lirf/core/fields.hpp, LirfPipeline::save). A stage's result
  // depends on its own settings and, through its inputs, on every earlier stage's, which are
  // recorded there: so seed, which every stage's random streams derive from, is stage 1's.
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<LirfStageConfig>() == 12, "LirfStageConfig has another field: add it to visit_fields");
    v("positives", positives, Stage::vice);
    v("vice_steps", vice_steps, Stage::vice);
    v("vice", vice, Stage::vice);
    v("negatives", negatives, Stage::negatives);
    v("negative_rollouts", negative_rollouts, Stage::negatives);
    v("irf_steps", irf_steps, Stage::irf);
    v("replace_destroyed_positives", replace_destroyed_positives, Stage::irf);
    v("lirf_steps", lirf_steps, Stage::lirf);
    v("task_reward", task_reward, Stage::lirf);
    v("irf_refresh", irf_refresh, Stage::lirf);
    v("start", start, Stage::lirf);
    v("seed", seed, Stage::vice);
  }
};

// The stages' settings and the agents' own configurations: TaskConfig for pi_T^0 and pi_T,
// ProbeConfig for pi_R.
template <AgentConfig TaskConfig = SacConfig, AgentConfig ProbeConfig = SacConfig>
struct BasicLirfPipelineConfig : LirfStageConfig {
  TaskConfig task;                      // pi_T^0 (stage 1) and, unless lirf_task is set, pi_T (stage 4)
  std::optional<TaskConfig> lirf_task;  // stage 4's pi_T when it should learn differently from pi_T^0
  ProbeConfig probe;                    // pi_R

  const TaskConfig& stage4_task() const { return lirf_task ? *lirf_task : task; }

  // The same settings with another probe configuration (a fixed probe keeps none).
  template <AgentConfig P>
  BasicLirfPipelineConfig<TaskConfig, P> with_probe(P p) const {
    BasicLirfPipelineConfig<TaskConfig, P> c;
    static_cast<LirfStageConfig&>(c) = *this;
    c.task = task;
    c.lirf_task = lirf_task;
    c.probe = std::move(p);
    return c;
  }

  void validate() const {
    LirfStageConfig::validate();
    task.validate();
    if (lirf_task) lirf_task->validate();
    probe.validate();
  }

  // As LirfStageConfig's, and the agents' configurations: pi_T^0's in stage 1, pi_R's in
  // stage 3, and as lirf_task the one stage 4's pi_T is built from, whether lirf_task is set or
  // falls back to task (the same agent either way).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<BasicLirfPipelineConfig>() == 4,
                  "BasicLirfPipelineConfig has another field: add it to visit_fields");
    LirfStageConfig::visit_fields(v);
    v("task", task, Stage::vice);
    v("lirf_task", stage4_task(), Stage::lirf);
    v("probe", probe, Stage::irf);
  }
};

// The pipeline's configuration for SAC agents (the bundled examples').
using LirfPipelineConfig = BasicLirfPipelineConfig<>;

// A stage-1 component for Env: a RewardSource that seeds positives and owns a classifier of frames.
template <class V, class Env>
concept ViceStageFor =
    ActionableEnvironment<Env> && RewardSource<V, Env> && std::constructible_from<V, const ViceConfig&, Rng&> &&
    requires(V& v, const V& cv, Env& env, const std::vector<typename Env::State>& p) {
      v.add_positives(env, p);
      requires Classifier<std::remove_cvref_t<decltype(cv.classifier())>, FrameOf<Env>>;
      requires Checkpointable<std::remove_cvref_t<decltype(v.classifier())>>;
    };

// A learner the pipeline can build from its own Config, train and checkpoint (extension.hpp).
template <class A, class Env>
concept PipelineAgentFor = Agent<A, Env> && Configurable<A> && Checkpointable<A>;

// A configuration with an off-policy warm-up, `learning_starts` steps of uniform-random actions
// before learning (SacConfig's). IrfRefreshConfig::warm_up = false sets it to 0 for the
// refreshed copy of pi_R; a probe whose Config has none cannot be asked to skip it.
template <class C>
concept WarmUpConfig = requires(C& c) { c.learning_starts = 0; };

// The probe: a learner for the IRF POMDP, or a fixed Policy in the probe view (Manual IRF).
template <class P, class Env>
concept ProbeFor = InteractiveEnvironment<Env> &&
                   (PipelineAgentFor<P, ProbeOf<Env>> || PolicyFor<P, ProbeOf<Env>>);

// The paper's SAC for Env's task and for its probe, exploring with Noise (rl/exploration_noise.hpp):
// LirfPipeline<World, DefaultTaskSac<World, Ar1Noise>> gives pi_T^0 and pi_T AR(1) noise, each
// with its own parameters in task.noise and lirf_task->noise (beta = 0 is white noise).
template <InteractiveEnvironment Env, template <int> class Noise = WhiteNoise>
using DefaultTaskSac = SacWithNoise<dim_v<typename Env::Observation>, dim_v<typename Env::Action>, Noise>;
template <InteractiveEnvironment Env, template <int> class Noise = WhiteNoise>
using DefaultProbeSac =
    SacWithNoise<dim_v<typename ProbeOf<Env>::Observation>, dim_v<typename ProbeOf<Env>::Action>, Noise>;
template <class Env>
using DefaultVice = Vice<DefaultClassifierNet<dim_v<FrameOf<Env>>>>;

namespace pipeline_detail {
// Settings added or removed since checkpoints were first written, at the value that changes
// nothing: a checkpoint that lacks an added one, or holds a removed one at that value, resumes
// (ConfigRecord::Neutral). Any other value is a different configuration, and load() says so.
inline constexpr ConfigRecord::Neutral neutral_fields[] = {
    {"reperformed_outcomes", "true"},    // IrfRefreshConfig, added 2026-12-17: as before, all outcomes
    {"exploration_correlation", "0"},    // SacConfig, removed 2026-12-17 (now Sac's Noise): white noise
    {"exploration_octaves", "0"},        // likewise
    {"dense", "1"},                      // TaskRewardConfig, added 2026-12-18: Eq. 2's dense term
};
// SplitMix64: independent seeds for the pipeline's streams from one seed.
inline std::uint64_t mix(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
template <class T, class Cfg>
T make(const Cfg& cfg, std::uint64_t seed) {
  Rng rng(seed);
  return T(cfg, rng);
}
template <class P>
struct probe_config { using type = NoConfig; };
// Visitors of LirfPipeline::visit_results. A field marked `optional` may be missing from a
// checkpoint written before it existed; it then loads as zero.
struct Optional {};
inline constexpr Optional may_be_missing{};

// The largest counter a checkpoint may hold: statistics() hands counters out as doubles, which
// are exact up to 2^53, and no run counts that far (it would take a billion steps a second for
// over a hundred days), so anything larger is damage, not a result.
inline constexpr std::int64_t max_count = std::int64_t{1} << 53;

struct Saver {
  static constexpr bool loads = false;
  CheckpointWriter& w;
  template <class L> void learner(const char* key, L& l) { save_learner(w, key, l); }
  template <class S> void states(const char* key, const std::vector<S>& s) { put_states(w, key, s); }
  template <class T> void count(const char* key, const T& v, Optional = {}) {
    w.put_int(key, static_cast<std::int64_t>(v));
  }
  void probability(const char* key, double v) { w.put_scalar(key, v); }
  bool present(const char*, bool here) const { return here; }
};

// Loads what it visits and refuses what no run produces: a counter outside [0, max_count], a
// probability outside [0, 1], an empty P or N (their stage draws at least one), a non-finite
// network parameter or optimiser state (load_learner), so a damaged checkpoint fails here,
// naming the entry, rather than a stage later.
template <class State>
struct Loader {
  static constexpr bool loads = true;
  const CheckpointReader& r;
  template <class L> void learner(const char* key, L& l) { load_learner(r, key, l); }
  void states(const char* key, std::vector<State>& s) {
    s = get_states<State>(r, key);
    if (s.empty()) throw Error(r.where(), std::string("entry '") + key + "' holds no states, but its stage is done", "0");
  }
  template <class T> void count(const char* key, T& v) { v = static_cast<T>(r.get_int(key, 0, max_count)); }
  template <class T> void count(const char* key, T& v, Optional) {
    v = r.has(key) ? static_cast<T>(r.get_int(key, 0, max_count)) : T(0);
  }
  void probability(const char* key, double& v) {
    v = r.get_scalar(key);
    if (!(v >= 0 && v <= 1))  // NaN fails too
      throw Error(r.where(), std::string("entry '") + key + "' must be a probability in [0, 1]", to_text(v));
  }
  bool present(const char* key, bool) const { return r.has(key); }
};

struct Statistics {
  static constexpr bool loads = false;
  std::vector<std::pair<std::string, double>> values;
  template <class L> void learner(const char*, const L&) {}
  template <class S> void states(const char* key, const std::vector<S>& s) {
    values.emplace_back(key, static_cast<double>(s.size()));
  }
  template <class T> void count(const char* key, const T& v, Optional = {}) { values.emplace_back(key, double(v)); }
  void probability(const char* key, double v) { values.emplace_back(key, v); }
  bool present(const char*, bool here) const { return here; }
};

template <Configurable P>
struct probe_config<P> { using type = typename P::Config; };

// Records the fields of a pipeline configuration that visit_fields assigns to `stage`.
struct StageRecorder {
  ConfigRecord& record;
  Stage stage;
  template <class T>
  void operator()(const char* name, const T& value, Stage of) const {
    if (of == stage) record.add_value(name, value);
  }
};

// The checkpoint entry that holds stage s's record.
inline std::string record_key(Stage s) { return std::string("lirf/config/") + stage_name(s); }
}  // namespace pipeline_detail

template <InteractiveEnvironment Env, class TaskAgent = DefaultTaskSac<Env>, class ViceT = DefaultVice<Env>,
          class ProbeAgent = DefaultProbeSac<Env>>
  requires PipelineAgentFor<TaskAgent, Env> && ViceStageFor<ViceT, Env> && ProbeFor<ProbeAgent, Env> &&
           SerializableState<typename Env::State>
class LirfPipeline {
 public:
  using World = Env;
  using TaskAgentType = TaskAgent;
  using ProbeAgentType = ProbeAgent;
  using ViceType = ViceT;
  using State = typename Env::State;
  using ClassifierType = std::remove_cvref_t<decltype(std::declval<const ViceT&>().classifier())>;
  static constexpr bool learned_probe = PipelineAgentFor<ProbeAgent, ProbeOf<Env>>;
  using TaskConfig = typename TaskAgent::Config;
  using ProbeConfig = typename pipeline_detail::probe_config<ProbeAgent>::type;
  using Config = BasicLirfPipelineConfig<TaskConfig, ProbeConfig>;
  // Called after every training episode of every stage (progress, logging).
  using EpisodeCallback = std::function<void(Stage, const EpisodeInfo&)>;

  // A learned probe is built from cfg.probe; a fixed (scripted) one is passed in, and then any
  // probe configuration is accepted and ignored.
  LirfPipeline(Env& env, const Config& cfg)
    requires learned_probe
      : LirfPipeline(env, cfg, pipeline_detail::make<ProbeAgent>(cfg.probe, pipeline_detail::mix(cfg.seed, 3))) {}
  LirfPipeline(Env& env, const Config& cfg, ProbeAgent probe)
      : env_(env), cfg_((cfg.validate(), cfg)),
        task0_(pipeline_detail::make<TaskAgent>(cfg_.task, pipeline_detail::mix(cfg_.seed, 1))),
        vice_(pipeline_detail::make<ViceT>(cfg_.vice, pipeline_detail::mix(cfg_.seed, 2))), probe_(std::move(probe)),
        task_(pipeline_detail::make<TaskAgent>(cfg_.stage4_task(), pipeline_detail::mix(cfg_.seed, 4))) {
    if (cfg_.irf_refresh.enabled() && !learned_probe)
      throw Error("LirfPipeline", "irf_refresh needs a learned probe, not a fixed policy",
                  "every = " + to_text(cfg_.irf_refresh.every));
    if constexpr (!WarmUpConfig<ProbeConfig>) {
      if (cfg_.irf_refresh.enabled() && !cfg_.irf_refresh.warm_up)
        throw Error("LirfPipeline", "irf_refresh.warm_up = false needs a probe Config with a warm-up (learning_starts)",
                    "warm_up = false");
    }
  }
  template <AgentConfig Other>
    requires(!learned_probe && !std::same_as<Other, ProbeConfig>)
  LirfPipeline(Env& env, const BasicLirfPipelineConfig<TaskConfig, Other>& cfg, ProbeAgent probe)
      : LirfPipeline(env, cfg.with_probe(ProbeConfig{}), std::move(probe)) {}

  Stage stages_done() const { return done_; }
  void on_episode(EpisodeCallback cb) { on_episode_ = std::move(cb); }

  // Stage 1: P from the user, then D and pi_T^0 by VICE.
  void run_vice() {
    expect(Stage::none, "run_vice");
    Rng rng = stage_rng(Stage::vice);
    p_ = draw_positives(env_, cfg_.positives, rng);
    vice_.add_positives(env_, p_);
    train(env_, task0_, vice_, cfg_.vice_steps, rng, callback(Stage::vice));
    done_ = Stage::vice;
  }

  // Stage 2: N, the final states of n rollouts of pi_T^0.
  void run_negatives() {
    expect(Stage::vice, "run_negatives");
    Rng rng = stage_rng(Stage::negatives);
    n_ = collect_negatives(env_, task0_, cfg_.negatives, rng, cfg_.negative_rollouts);
    done_ = Stage::negatives;
  }

  // Stage 3: pi_R in the IRF POMDP against Eq. 1 (nothing to train for a scripted probe).
  void run_irf() {
    expect(Stage::negatives, "run_irf");
    if constexpr (learned_probe) {
      Rng rng = stage_rng(Stage::irf);
      auto run = [&](auto keeper) {
        auto r = train_irf(env_, probe_, vice_.classifier(), p_, n_, cfg_.irf_steps, rng, std::move(keeper),
                           callback(Stage::irf));
        irf_report_ = r.report;
        p_ = std::move(r.positives);
      };
      if (cfg_.replace_destroyed_positives) run(ReplaceDestroyedExamples{});
      else run(RestoreExamples{});
    }
    done_ = Stage::irf;
  }

  // Stage 4: pi_T against Eq. 2, fine-tuned from pi_T^0 or from scratch. With irf_refresh,
  // a copy of stage 3's pi_R keeps learning on pi_T's outcomes (irf_refresh.hpp); stage 3's
  // pi_R itself is kept as it was, and probe_policy() is the refreshed one from here on. The
  // copy takes pi_R's networks, optimisers and temperature but not its replay buffer, which
  // no checkpoint holds: so a run resumed after stage 3 refreshes exactly as an unbroken one.
  void run_lirf() {
    expect(Stage::irf, "run_lirf");
    Rng rng = stage_rng(Stage::lirf);
    if (cfg_.start == LirfStart::fine_tune) copy_learner(task0_, task_);
    bool refreshed = false;
    if constexpr (learned_probe) {
      if (cfg_.irf_refresh.enabled()) {
        start_refreshed_probe();
        const auto r = train_lirf_refreshed(env_, task_, vice_.classifier(), *refreshed_, p_, n_, cfg_.task_reward,
                                            cfg_.irf_refresh, cfg_.lirf_steps, rng, callback(Stage::lirf));
        task_reward_stats_ = r.task_reward;
        refresh_stats_ = r.refresh;
        refreshed = true;
      }
    }
    if (!refreshed)
      task_reward_stats_ = train_lirf(env_, task_, vice_.classifier(), probe_, cfg_.task_reward, cfg_.lirf_steps, rng,
                               callback(Stage::lirf));
    done_ = Stage::lirf;
  }

  // Runs the stages not yet done, up to and including `until`; with a path, saves a checkpoint
  // after each one.
  void run(const std::filesystem::path& checkpoint = {}, Stage until = Stage::lirf) {
    while (done_ < until) {
      switch (done_) {
        case Stage::none: run_vice(); break;
        case Stage::vice: run_negatives(); break;
        case Stage::negatives: run_irf(); break;
        case Stage::irf: run_lirf(); break;
        case Stage::lirf: break;
      }
      if (!checkpoint.empty()) save(checkpoint);
    }
  }

  // Everything the finished stages produced: networks, optimisers, P, N, counters; and for each
  // finished stage, as lirf/config/<stage>, the record of the configuration that produced it
  // (stage_record), except for a stage loaded from a checkpoint that had none: what produced
  // that one is unknown, and stays so.
  void save(const std::filesystem::path& path) {
    CheckpointWriter w;
    w.put_string("lirf/kind", "lirf-pipeline-1");
    w.put_int("lirf/stages_done", static_cast<int>(done_));
    w.put_int("lirf/seed", static_cast<std::int64_t>(cfg_.seed));
    for (int s = 1; s <= static_cast<int>(done_); ++s)
      if (!unrecorded_[static_cast<std::size_t>(s)])
        w.put_string(pipeline_detail::record_key(Stage(s)), stage_record(Stage(s)).text());
    pipeline_detail::Saver saver{w};
    visit_results(*this, saver, done_);
    w.write(path);
  }

  // Restores a pipeline saved by save(); the next run() continues after the last saved stage.
  // With `last`, restores no stage after it, so later stages run again (e.g. stage 4 with
  // another configuration on the same D, N and pi_R). Must be called on a pipeline that has
  // not run yet (its networks are overwritten).
  //
  // Resuming continues the run that wrote the checkpoint, so every stage it restores must have
  // been produced by this pipeline's configuration: its record (see save) must equal
  // stage_record() here, else lirf::Error names the first differing field with both values,
  // before anything is overwritten. Only the stages restored are compared, so load(path,
  // Stage::irf) takes another stage-4 setting. A checkpoint written before records existed is
  // accepted without them (what produced it is unknown), but for the seed, which it holds.
  //
  // What it loads is checked as it goes (the Loader above, and check_loaded), and a pipeline
  // whose load failed once it had begun to overwrite its networks refuses to run or load
  // again: it is neither fresh nor restored.
  void load(const std::filesystem::path& path, Stage last = Stage::lirf) {
    expect(Stage::none, "load");
    const int upto = static_cast<int>(last);
    if (upto < 0 || upto > 4)
      throw Error("LirfPipeline::load(" + path.string() + ")", "last must be a Stage", to_text(upto));
    const CheckpointReader r(path);
    const Stage done = stages_in(r, "LirfPipeline::load(" + path.string() + ")");
    const auto stage = static_cast<Stage>(std::min(static_cast<int>(done), upto));
    check_configuration(r, stage, "LirfPipeline::load(" + path.string() + ")");
    pipeline_detail::Loader<State> loader{r};
    try {
      visit_results(*this, loader, stage);
      check_loaded(r, stage);
    } catch (...) {
      partly_loaded_ = true;
      throw;
    }
    for (int s = 1; s <= static_cast<int>(stage); ++s)
      unrecorded_[static_cast<std::size_t>(s)] = !r.has(pipeline_detail::record_key(Stage(s)));
    done_ = stage;
  }

  // The last stage of the checkpoint at `path` that was produced, as was every stage before it,
  // under this pipeline's configuration (Stage::none if stage 1 was not): load(path,
  // matching_stages(path)) keeps exactly the stages whose configuration still matches and
  // leaves the rest to run again, where load(path) would refuse. A stage without a record
  // counts as matching, as load() accepts it.
  Stage matching_stages(const std::filesystem::path& path) const {
    const std::string where = "LirfPipeline::matching_stages(" + path.string() + ")";
    const CheckpointReader r(path);
    const Stage done = stages_in(r, where);
    for (int k = 1; k <= static_cast<int>(done); ++k)
      if (configuration_difference(r, static_cast<Stage>(k), where)) return static_cast<Stage>(k - 1);
    return done;
  }

  // Stage 1's D alone, from a checkpoint of this pipeline type that holds it, whatever
  // configuration produced it, into `d` (built from any ClassifierConfig: the frame buffers are
  // its own, the networks and optimiser the checkpoint's). For a program that takes D without
  // resuming the run, as the Manual IRF baseline does; load() is for resuming. Returns the seed
  // of the run that trained D.
  static std::uint64_t load_classifier(const std::filesystem::path& path, ClassifierType& d) {
    const std::string where = "LirfPipeline::load_classifier(" + path.string() + ")";
    const CheckpointReader r(path);
    const Stage done = stages_in(r, where);
    if (done < Stage::vice) throw Error(where, "needs a checkpoint with stage 'vice' done", stage_name(done));
    load_learner(r, "classifier", d);
    d.set_updates(r.get_int("classifier/updates", 0, pipeline_detail::max_count));
    return static_cast<std::uint64_t>(r.get_int("lirf/seed"));
  }

  // The configuration that produces stage s, as save() records it: lirf_version, then every
  // setting visit_fields assigns to s (with the agents' configurations as task, lirf_task and
  // probe), in that order, as key=value lines (io/config_record.hpp).
  ConfigRecord stage_record(Stage s) const {
    ConfigRecord r;
    r.add("lirf_version", std::string(version));
    cfg_.visit_fields(pipeline_detail::StageRecorder{r, s});
    return r;
  }

  // The finished stages' counters by their checkpoint keys, and |P| and |N| (for logs).
  std::vector<std::pair<std::string, double>> statistics() const {
    pipeline_detail::Statistics stats;
    visit_results(*this, stats, done_);
    return std::move(stats.values);
  }

  // The verdict threshold that best separates probe_policy()'s outcomes on P from those on N
  // (threshold.hpp): stage 4's judge with that threshold, for VerifyConfig::judge. Moves the
  // world; reads no ground truth.
  JudgeCalibration calibrate_threshold(Rng& rng) {
    if (done_ < Stage::irf)
      throw Error("LirfPipeline::calibrate_threshold", "needs stage 'irf' done", stage_name(done_));
    return lirf::calibrate_threshold(env_, probe_policy(), vice_.classifier(), p_, n_, rng, cfg_.task_reward.judge);
  }

  // D with the Platt scaling of a calibration (calibrate_threshold(rng).scaling): a Classifier
  // that Verify and evaluate_irf judge at the paper's 0.5. It refers to this pipeline's D, so
  // the pipeline must outlive it.
  CalibratedClassifier<ClassifierType> calibrated_classifier(const JudgeCalibration& c) const {
    return CalibratedClassifier<ClassifierType>(vice_.classifier(), c.scaling);
  }

  const Config& config() const { return cfg_; }
  Env& env() { return env_; }
  TaskAgent& initial_task_policy() { return task0_; }  // pi_T^0 (VICE)
  TaskAgent& task_policy() { return task_; }           // pi_T (LIRF)
  // pi_R: stage 3's, or after a refreshed stage 4 the one that kept learning.
  ProbeAgent& probe_policy() {
    if constexpr (learned_probe)
      if (refreshed_) return *refreshed_;
    return probe_;
  }
  ProbeAgent& stage3_probe_policy() { return probe_; }  // pi_R as stage 3 left it
  const ClassifierType& classifier() const { return vice_.classifier(); }  // D
  ViceT& vice() { return vice_; }
  const std::vector<State>& positives() const { return p_; }
  const std::vector<State>& negatives() const { return n_; }
  const IrfReport& irf_report() const { return irf_report_; }
  const TaskRewardStats& task_reward_stats() const { return task_reward_stats_; }
  const IrfRefreshStats& refresh_stats() const { return refresh_stats_; }
  Rng stage_rng(Stage s) const { return Rng(pipeline_detail::mix(cfg_.seed, 100 + static_cast<std::uint64_t>(s))); }

 private:
  void expect(Stage before, const char* what) const {
    if (partly_loaded_)
      throw Error(std::string("LirfPipeline::") + what,
                  "a load() that failed left this pipeline partly overwritten; build a new one", "");
    if (done_ != before)
      throw Error(std::string("LirfPipeline::") + what,
                  std::string("needs stage '") + stage_name(before) + "' done last", stage_name(done_));
  }
  // The stage results, stage by stage, under their checkpoint keys: the one list save(), load()
  // and statistics() visit (as Sac::visit_state lists Sac's numbers). `self` is this pipeline,
  // const for a visitor that only reads. Keys never change: old checkpoints must still load.
  template <class Self, class V>
  static void visit_results(Self& self, V& v, Stage upto) {
    if (upto >= Stage::vice) {
      v.learner("task0", self.task0_);
      v.learner("classifier", self.vice_.classifier());
      std::int64_t updates = self.vice_.classifier().stats().updates;
      v.count("classifier/updates", updates);
      if constexpr (V::loads) self.vice_.classifier().set_updates(updates);
      v.states("P", self.p_);
    }
    if (upto >= Stage::negatives) v.states("N", self.n_);
    if (upto >= Stage::irf) {
      if constexpr (Checkpointable<ProbeAgent>) v.learner("probe", self.probe_);
      v.count("irf/episodes", self.irf_report_.episodes);
      v.count("irf/positive_episodes", self.irf_report_.positive_episodes);
      v.count("irf/positives_replaced", self.irf_report_.positives_replaced);
    }
    if (upto >= Stage::lirf) {
      v.learner("task", self.task_);
      v.count("lirf/episodes", self.task_reward_stats_.episodes);
      v.probability("lirf/mean_d_star", self.task_reward_stats_.mean_d_star);
      v.probability("lirf/last_d_star", self.task_reward_stats_.last_d_star);
      v.count("lirf/retried", self.task_reward_stats_.retried, pipeline_detail::may_be_missing);  // older files: none
      if constexpr (learned_probe) {
        // Present when stage 4 refreshed a copy of pi_R.
        if (v.present("refresh/refreshes", self.refreshed_.has_value())) {
          if constexpr (V::loads) self.start_refreshed_probe();
          v.learner("probe_refreshed", *self.refreshed_);
          v.count("refresh/refreshes", self.refresh_stats_.refreshes);
          v.count("refresh/probe_episodes", self.refresh_stats_.probe_episodes);
          v.count("refresh/outcomes", self.refresh_stats_.outcomes);
        }
      }
    }
  }

  // The stages a pipeline checkpoint holds; lirf::Error(where, ...) for any other checkpoint.
  static Stage stages_in(const CheckpointReader& r, const std::string& where) {
    if (!r.has("lirf/kind") || r.get_string("lirf/kind") != "lirf-pipeline-1")
      throw Error(where, "not a LIRF pipeline checkpoint", "");
    const std::int64_t k = r.get_int("lirf/stages_done");
    if (k < 0 || k > 4) throw Error(where, "stages_done out of range", to_text(k));
    return static_cast<Stage>(k);
  }

  // The stages up to `upto` against their records (see load).
  void check_configuration(const CheckpointReader& r, Stage upto, const std::string& where) const {
    for (int k = 1; k <= static_cast<int>(upto); ++k)
      if (auto e = configuration_difference(r, static_cast<Stage>(k), where)) throw *e;
  }
  // Stage s's record against stage_record(s): the error load() gives for the first difference,
  // or nothing if they agree or the checkpoint has no record (for stage 1 then, the seed).
  std::optional<Error> configuration_difference(const CheckpointReader& r, Stage s, const std::string& where) const {
    auto differs = [&](const std::string& key, const std::string& there, const std::string& here) {
      return Error(where, std::string("stage '") + stage_name(s) + "' was produced under another configuration, " + key +
                              "=" + there + " in the checkpoint",
                   key + "=" + here);
    };
    const std::string key = pipeline_detail::record_key(s);
    if (r.has(key)) {
      const ConfigRecord there = ConfigRecord::parse(r.get_string(key), r.where() + ", entry '" + key + "'");
      if (const auto d = ConfigRecord::first_difference(stage_record(s), there, pipeline_detail::neutral_fields))
        return differs(d->key, d->there, d->here);
    } else if (s == Stage::vice && r.has("lirf/seed")) {
      const auto seed = static_cast<std::uint64_t>(r.get_int("lirf/seed"));
      if (seed != cfg_.seed) return differs("seed", to_text(seed), to_text(cfg_.seed));
    }
    return std::nullopt;
  }

  // What the Loader cannot see entry by entry: counters that count a part of another.
  void check_loaded(const CheckpointReader& r, Stage upto) const {
    auto at_most = [&](const char* key, long v, const char* of, long total) {
      if (v > total)
        throw Error(r.where(), std::string("entry '") + key + "' must be at most '" + of + "' = " + to_text(total),
                    to_text(v));
    };
    if (upto >= Stage::irf)
      at_most("irf/positive_episodes", irf_report_.positive_episodes, "irf/episodes", irf_report_.episodes);
    if (upto >= Stage::lirf)  // a re-perform follows a paid episode
      at_most("lirf/retried", task_reward_stats_.retried, "lirf/episodes", task_reward_stats_.episodes);
  }

  void start_refreshed_probe() {
    if constexpr (learned_probe) {
      // A trained copy; without warm_up it skips the warm-up steps (irf_refresh.hpp).
      ProbeConfig c = cfg_.probe;
      if constexpr (WarmUpConfig<ProbeConfig>)
        if (!cfg_.irf_refresh.warm_up) c.learning_starts = 0;
      refreshed_.emplace(pipeline_detail::make<ProbeAgent>(c, pipeline_detail::mix(cfg_.seed, 5)));
      copy_learner(probe_, *refreshed_);
    }
  }
  auto callback(Stage s) {
    return [this, s](const EpisodeInfo& info) {
      if (on_episode_) on_episode_(s, info);
    };
  }

  Env& env_;
  Config cfg_;
  TaskAgent task0_;
  ViceT vice_;
  ProbeAgent probe_;
  TaskAgent task_;
  std::vector<State> p_, n_;
  Stage done_ = Stage::none;
  IrfReport irf_report_;
  TaskRewardStats task_reward_stats_;
  std::optional<ProbeAgent> refreshed_;  // stage 4's learning copy of pi_R (irf_refresh only)
  IrfRefreshStats refresh_stats_;
  EpisodeCallback on_episode_;
  bool partly_loaded_ = false;  // a load() failed after it began to overwrite (see load)
  std::array<bool, 5> unrecorded_{};  // by Stage: loaded from a checkpoint without its record
};

}  // namespace lirf
