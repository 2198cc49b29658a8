// Unit tests of include/lirf/reward/pipeline.hpp (the composed Alg. 1)
// on the toy MiniDoor world (shared fixtures: support/reward_fixtures.hpp).
#include <limits>

#include "support/checkpoints.hpp"
#include "support/reward_fixtures.hpp"

using namespace reward_test;

// ---- compile-time contracts ------------------------------------------------------------------

template <class... T>
concept Composes = requires { typename lirf::LirfPipeline<T...>; };

static_assert(lirf::InteractiveEnvironment<MiniDoor>);
static_assert(lirf::InteractiveEnvironment<World>);
static_assert(lirf::InteractiveEnvironment<GuardedWorld>);
static_assert(std::same_as<lirf::FrameOf<GuardedWorld>, Vec<3>>);
static_assert(lirf::Classifier<lirf::SuccessClassifier<TinyNet>, Vec<3>>);
static_assert(lirf::RewardSource<TinyVice, World>);
static_assert(!lirf::RewardSource<lirf::Vice<lirf::Mlp<4, 8, 1>>, World>);  // judges 4-d frames
static_assert(lirf::RewardSource<lirf::GroundTruthReward, World>);
static_assert(!lirf::RewardSource<lirf::GroundTruthReward, lirf::Pendulum>);  // no success()
static_assert(lirf::SerializableState<MiniDoor::State> && lirf::SerializableState<Blob> &&
              lirf::SerializableState<Pair> && !lirf::SerializableState<int>);
static_assert(Composes<World, TinyTask, TinyVice, TinyProbe>);
static_assert(Composes<World, TinyTask, TinyVice, lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>>);  // Manual IRF
static_assert(!Composes<lirf::Pendulum, lirf::Sac<3, 1>, lirf::Vice<lirf::Mlp<3, 8, 1>>, lirf::Sac<3, 1>>);
static_assert(!Composes<World, lirf::Sac<3, 2>, TinyVice, TinyProbe>);           // task agent for another world
static_assert(!Composes<World, TinyTask, lirf::Vice<lirf::Mlp<12, 8, 1>>, TinyProbe>);  // D on histories
static_assert(!Composes<World, TinyTask, TinyVice, TinyTask>);                    // probe in the task's space

TEST_CASE("pipeline stages run in order and report what they produced") {
  World env;
  TinyLirf lirf(env, tiny_pipeline());
  CHECK(contains(error_text([&] { lirf.run_irf(); }), "needs stage 'negatives'"));
  lirf.run_vice();
  CHECK(lirf.stages_done() == lirf::Stage::vice);
  CHECK(lirf.positives().size() == 12);
  CHECK(lirf.initial_task_policy().steps() == 240);
  CHECK(lirf.classifier().negatives().size() == 240);
  CHECK(lirf.classifier().stats().updates == 60);
  lirf.run_negatives();
  CHECK(lirf.negatives().size() == 6);
  lirf::Rng crng(9);
  CHECK(contains(error_text([&] { lirf.calibrate_threshold(crng); }), "needs stage 'irf' done"));
  lirf.run_irf();
  // The pipeline's calibration is the free function on its pi_R, D, P and N.
  lirf::Rng a(9), b(9);
  const auto mine = lirf.calibrate_threshold(a);
  const auto direct =
      lirf::calibrate_threshold(env, lirf.probe_policy(), lirf.classifier(), lirf.positives(), lirf.negatives(), b);
  CHECK(mine.judge.threshold == direct.judge.threshold);
  CHECK(mine.balanced_accuracy() == direct.balanced_accuracy());
  CHECK(mine.judge.threshold >= 0);
  CHECK(mine.judge.threshold < 1);
  // D calibrated by that calibration's Platt scaling, as the pipeline hands it out.
  const auto d_cal = lirf.calibrated_classifier(mine);
  CHECK(&d_cal.uncalibrated() == &lirf.classifier());
  CHECK(d_cal.calibration().a == mine.scaling.a);
  CHECK(d_cal.calibration().b == mine.scaling.b);
  const auto o = lirf::frame(env);
  CHECK(d_cal.logit(o) == static_cast<lirf::Scalar>(mine.scaling.calibrated_logit(lirf.classifier().logit(o))));
  CHECK(lirf.irf_report().episodes == 40);
  CHECK(lirf.irf_report().positive_episodes == 20);
  CHECK(lirf.probe_policy().steps() == 120);
  lirf.run_lirf();
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.task_policy().steps() == 240);
  CHECK(contains(error_text([&] { lirf.run_vice(); }), "needs stage 'none'"));
}

TEST_CASE("stage 4's pi T learns with lirf_task when it is set and pi T0 with task") {
  World env;
  auto cfg = tiny_pipeline(5);
  {
    TinyLirf same(env, cfg);
    CHECK(same.task_policy().config().batch_size == 32);
  }
  cfg.lirf_task = cfg.task;
  cfg.lirf_task->batch_size = 16;
  TinyLirf lirf(env, cfg);
  CHECK(lirf.initial_task_policy().config().batch_size == 32);
  CHECK(lirf.task_policy().config().batch_size == 16);
}

// TinyTask exploring with AR(1) noise.
using RedTask = lirf::Sac<12, 2, lirf::Mlp<12, 16, 16, 4>, lirf::Mlp<14, 16, 16, 1>, lirf::Ar1Noise<2>>;
using RedLirf = lirf::LirfPipeline<World, RedTask, TinyVice, TinyProbe>;
static_assert(std::same_as<decltype(RedLirf::Config::task), lirf::BasicSacConfig<lirf::Ar1NoiseConfig>>);
static_assert(std::same_as<lirf::DefaultTaskSac<World>, lirf::Sac<12, 2>>);
static_assert(std::same_as<lirf::DefaultTaskSac<World, lirf::Ar1Noise>::NoiseType, lirf::Ar1Noise<2>>);
static_assert(Composes<World, lirf::DefaultTaskSac<World, lirf::PinkLikeNoise>, TinyVice, TinyProbe>);

TEST_CASE("stage 4's pi T can explore with noise of its own while pi T0 explores with SAC's") {
  // A task agent with AR(1) noise, white (beta = 0) for pi T0 and correlated for stage 4's pi T.
  // beta = 0 draws what white noise draws, so stage 1 trains the white pipeline's pi T0 exactly.
  const auto white = tiny_pipeline(5);
  RedLirf::Config cfg;
  static_cast<lirf::LirfStageConfig&>(cfg) = white;
  cfg.probe = white.probe;
  cfg.task = white.task.with_noise(lirf::Ar1NoiseConfig{.beta = 0});
  cfg.lirf_task = cfg.task;
  cfg.lirf_task->noise.beta = 0.8;
  World env, env2;
  RedLirf red(env, cfg);
  TinyLirf plain(env2, white);
  CHECK(red.initial_task_policy().config().noise.beta == 0);
  CHECK(red.task_policy().config().noise.beta == 0.8);
  red.run_vice();
  plain.run_vice();
  CHECK(learned_numbers(red.initial_task_policy()) == learned_numbers(plain.initial_task_policy()));
  // The records say which noise each stage explored with; the white pipeline's name none.
  CHECK(contains(red.stage_record(lirf::Stage::vice).text(), "\ntask.noise.beta=0\n"));
  CHECK(contains(red.stage_record(lirf::Stage::lirf).text(), "\nlirf_task.noise.beta=0.8\n"));
  CHECK_FALSE(contains(plain.stage_record(lirf::Stage::vice).text(), "noise"));
  CHECK_FALSE(contains(plain.stage_record(lirf::Stage::lirf).text(), "noise"));
  // Stage 4 explores differently from the white pipeline's, from the same pi T0, D and pi R.
  red.run();
  plain.run();
  CHECK(learned_numbers(red.stage3_probe_policy()) == learned_numbers(plain.stage3_probe_policy()));
  CHECK(learned_numbers(red.task_policy()) != learned_numbers(plain.task_policy()));
}

TEST_CASE("fine tuning starts pi T from pi T0 and from scratch does not") {
  for (auto start : {lirf::LirfStart::fine_tune, lirf::LirfStart::from_scratch}) {
    World env;
    auto cfg = tiny_pipeline();
    cfg.start = start;
    cfg.lirf_steps = 0;
    TinyLirf lirf(env, cfg);
    lirf.run();
    const bool same = learned_numbers(lirf.task_policy()) == learned_numbers(lirf.initial_task_policy());
    CHECK(same == (start == lirf::LirfStart::fine_tune));
    CHECK(lirf.task_policy().replay().size() == 0);  // VICE's rewards are not carried over
  }
}

TEST_CASE("learning code never calls success during VICE negatives IRF and LIRF") {
  GuardedWorld env;
  auto cfg = tiny_pipeline(11);
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, TinyProbe> lirf(env, cfg);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(lirf.run());
    lirf::Rng crng(3);
    CHECK_NOTHROW(lirf.calibrate_threshold(crng));
  }
  CHECK(env.base().calls() == 0);
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  // Nor does a stage 4 whose pi_R keeps learning on the task outcomes.
  auto refreshed_cfg = cfg;
  refreshed_cfg.irf_refresh.every = 2;
  refreshed_cfg.irf_refresh.steps = 3;
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, TinyProbe> refreshed(env, refreshed_cfg);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(refreshed.run());
  }
  CHECK(env.base().calls() == 0);
  CHECK(refreshed.refresh_stats().refreshes == 15);
  // A Manual IRF pipeline never reads it either.
  using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;
  lirf::LirfPipeline<GuardedWorld, TinyTask, TinyVice, Manual> manual(env, cfg, Manual{Vec<1>(0.7f)});
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_NOTHROW(manual.run());
  }
  CHECK(env.base().calls() == 0);
  // The guard does catch ground truth: evaluation and the GT keeper read it.
  lirf::Rng rng(1);
  {
    lirf::testing::ArmedScope armed(env.base());
    CHECK_THROWS_AS(lirf::evaluate(env, lirf.task_policy(), 1, rng), lirf::Error);
  }
  lirf::evaluate(env, lirf.task_policy(), 3, rng);
  CHECK(env.base().calls() == 4);
}

TEST_CASE("a refreshed stage 4 trains a copy of pi R and keeps stage 3's") {
  World env;
  auto cfg = tiny_pipeline(9);
  cfg.irf_refresh.every = 3;
  cfg.irf_refresh.steps = 2 * MiniDoor::Probe::horizon;
  TinyLirf lirf(env, cfg);
  lirf.run_vice();
  lirf.run_negatives();
  lirf.run_irf();
  const auto stage3 = learned_numbers(lirf.probe_policy());
  lirf.run_lirf();
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.refresh_stats().outcomes == 30);
  CHECK(lirf.refresh_stats().refreshes == 10);
  CHECK(lirf.refresh_stats().probe_episodes == 20);
  CHECK(learned_numbers(lirf.stage3_probe_policy()) == stage3);
  CHECK(learned_numbers(lirf.probe_policy()) != stage3);
  CHECK(lirf.probe_policy().steps() == 10 * cfg.irf_refresh.steps);  // its own counter: a fresh replay
  // Like any new SAC learner, the copy first takes the probe config's 50 uniform-random steps
  // (warm_up, the default) and then updates after every stored transition; without warm_up it
  // learns from its first step.
  CHECK(lirf.probe_policy().stats().updates == 10 * cfg.irf_refresh.steps - cfg.probe.learning_starts);
  {
    World env3;
    auto cold = cfg;
    cold.irf_refresh.warm_up = false;
    TinyLirf no_warm_up(env3, cold);
    no_warm_up.run();
    CHECK(no_warm_up.probe_policy().stats().updates == 10 * cfg.irf_refresh.steps);
    CHECK(learned_numbers(no_warm_up.probe_policy()) != learned_numbers(lirf.probe_policy()));
  }
  // Without refresh, probe_policy() stays stage 3's.
  World env2;
  TinyLirf fixed(env2, tiny_pipeline(9));
  fixed.run();
  CHECK(learned_numbers(fixed.probe_policy()) == stage3);
  CHECK(fixed.refresh_stats().refreshes == 0);
  // A fixed (scripted) probe cannot be refreshed.
  using Manual = lirf::testing::ConstantPolicy<Vec<4>, Vec<1>>;
  CHECK(contains(error_text([&] { lirf::LirfPipeline<World, TinyTask, TinyVice, Manual>(env, cfg, Manual{Vec<1>(0.7f)}); }),
                 "irf_refresh needs a learned probe"));
}

TEST_CASE("same seed gives a bit identical pipeline and another seed does not") {
  auto run = [](std::uint64_t seed) {
    World env;
    auto lirf = std::make_unique<TinyLirf>(env, tiny_pipeline(seed));
    lirf->run();
    return std::make_tuple(learned_numbers(lirf->task_policy()), learned_numbers(lirf->probe_policy()),
                           learned_numbers(lirf->vice().classifier()), lirf->negatives());
  };
  const auto a = run(21), b = run(21), c = run(22);
  CHECK(std::get<0>(a) == std::get<0>(b));
  CHECK(std::get<1>(a) == std::get<1>(b));
  CHECK(std::get<2>(a) == std::get<2>(b));
  CHECK(std::get<3>(a) == std::get<3>(b));
  CHECK(std::get<0>(a) != std::get<0>(c));
}

TEST_CASE("a pipeline resumed from any stage checkpoint matches an uninterrupted run") {
  TempDir dir("reward_resume");
  World env;
  TinyLirf full(env, tiny_pipeline(5));
  full.run();
  for (auto stop : {lirf::Stage::vice, lirf::Stage::negatives, lirf::Stage::irf}) {
    const auto path = dir.path / (std::string(lirf::stage_name(stop)) + ".ckpt");
    {
      World env1;
      TinyLirf first(env1, tiny_pipeline(5));
      while (first.stages_done() != stop) {
        switch (first.stages_done()) {
          case lirf::Stage::none: first.run_vice(); break;
          case lirf::Stage::vice: first.run_negatives(); break;
          default: first.run_irf(); break;
        }
      }
      first.save(path);
    }
    World env2;
    TinyLirf second(env2, tiny_pipeline(5));
    second.load(path);
    CHECK(second.stages_done() == stop);
    second.run(dir.path / "after.ckpt");
    CHECK(learned_numbers(second.task_policy()) == learned_numbers(full.task_policy()));
    CHECK(learned_numbers(second.probe_policy()) == learned_numbers(full.probe_policy()));
    CHECK(second.positives() == full.positives());
    CHECK(second.negatives() == full.negatives());
    CHECK(second.irf_report().positive_episodes == full.irf_report().positive_episodes);
  }
  // With a refreshing stage 4 too: the refreshed pi_R starts from stage 3's networks alone.
  {
    auto rcfg = tiny_pipeline(5);
    rcfg.irf_refresh.every = 2;
    rcfg.irf_refresh.steps = 3;
    World env4;
    TinyLirf whole(env4, rcfg);
    whole.run(dir.path / "refreshed.ckpt");
    World env5;
    TinyLirf again(env5, rcfg);
    again.load(dir.path / "irf.ckpt");
    again.run();
    CHECK(learned_numbers(again.task_policy()) == learned_numbers(whole.task_policy()));
    CHECK(learned_numbers(again.probe_policy()) == learned_numbers(whole.probe_policy()));
    CHECK(again.refresh_stats().probe_episodes == whole.refresh_stats().probe_episodes);
    World env6;
    TinyLirf reloaded(env6, rcfg);
    reloaded.load(dir.path / "refreshed.ckpt");
    CHECK(learned_numbers(reloaded.probe_policy()) == learned_numbers(whole.probe_policy()));
    CHECK(learned_numbers(reloaded.stage3_probe_policy()) == learned_numbers(whole.stage3_probe_policy()));
    CHECK(reloaded.refresh_stats().refreshes == whole.refresh_stats().refreshes);
  }
  // load(path, last) restores no stage after `last`: stage 4 runs again, here as before.
  {
    World env7;
    TinyLirf redo(env7, tiny_pipeline(5));
    redo.load(dir.path / "after.ckpt", lirf::Stage::irf);
    CHECK(redo.stages_done() == lirf::Stage::irf);
    CHECK(redo.task_reward_stats().episodes == 0);
    redo.run();
    CHECK(learned_numbers(redo.task_policy()) == learned_numbers(full.task_policy()));
    World env8;
    TinyLirf early(env8, tiny_pipeline(5));
    early.load(dir.path / "after.ckpt", lirf::Stage::vice);
    CHECK(early.stages_done() == lirf::Stage::vice);
    CHECK(early.negatives().empty());
  }
  // The final checkpoint restores everything, and a finished pipeline has nothing left to run.
  World env3;
  TinyLirf done(env3, tiny_pipeline(5));
  done.load(dir.path / "after.ckpt");
  CHECK(done.stages_done() == lirf::Stage::lirf);
  CHECK(learned_numbers(done.task_policy()) == learned_numbers(full.task_policy()));
  CHECK(learned_numbers(done.initial_task_policy()) == learned_numbers(full.initial_task_policy()));
  CHECK(done.task_reward_stats().mean_d_star == full.task_reward_stats().mean_d_star);
  done.run();
  CHECK(learned_numbers(done.task_policy()) == learned_numbers(full.task_policy()));
}

// load() took whatever the checksum sealed: an empty P or N, negative counters and NaN network
// parameters loaded, and failed a stage later in training or evaluation.
TEST_CASE("pipeline load refuses what no run produces naming the entry and the value") {
  TempDir dir("reward_load_checks");
  const auto good = dir.path / "good.ckpt", bad = dir.path / "bad.ckpt";
  {
    World env;
    TinyLirf lirf(env, tiny_pipeline(5));
    lirf.run(good);
  }
  // The message load() gives for `good` with one entry replaced by what put writes ("" if none).
  auto load_with = [&](const std::string& key, auto put, lirf::Stage last = lirf::Stage::lirf) {
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    edit_checkpoint(bad, [&](const std::string& name, lirf::CheckpointWriter& w) {
      if (name != key) return false;
      put(w);
      return true;
    });
    World env;
    TinyLirf lirf(env, tiny_pipeline(5));
    const std::string text = error_text([&] { lirf.load(bad, last); });
    return text == "<no lirf::Error>" ? std::string() : text;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string actor = load_with("task0/actor", [&](lirf::CheckpointWriter& w) {
    lirf::Vector p = lirf::CheckpointReader(good).get<lirf::Vector>("task0/actor");
    p[3] = nan;
    w.put("task0/actor", p);
  });
  CHECK_MESSAGE(contains(actor, "entry 'task0/actor' must be finite (got nan at index 3)"), actor);
  CHECK(contains(actor, bad.string()));
  const std::string probe = load_with("probe/log_alpha", [&](lirf::CheckpointWriter& w) {
    w.put("probe/log_alpha", lirf::Vector::Constant(1, std::numeric_limits<float>::infinity()));
  });
  CHECK_MESSAGE(contains(probe, "entry 'probe/log_alpha' must be finite (got inf at index 0)"), probe);

  auto put_int = [](const char* key, std::int64_t v) { return [=](lirf::CheckpointWriter& w) { w.put_int(key, v); }; };
  const std::string updates = load_with("classifier/updates", put_int("classifier/updates", -1));
  CHECK_MESSAGE(contains(updates, "entry 'classifier/updates' must be in [0, 9007199254740992] (got -1)"), updates);
  CHECK(contains(load_with("irf/episodes", put_int("irf/episodes", -40)), "entry 'irf/episodes' must be in [0,"));
  CHECK(contains(load_with("lirf/episodes", put_int("lirf/episodes", std::int64_t{1} << 60)), "(got 1152921504606846976)"));
  const std::string part = load_with("irf/positive_episodes", put_int("irf/positive_episodes", 41));
  CHECK_MESSAGE(contains(part, "entry 'irf/positive_episodes' must be at most 'irf/episodes' = 40 (got 41)"), part);
  CHECK(contains(load_with("lirf/retried", put_int("lirf/retried", 31)), "'lirf/retried' must be at most 'lirf/episodes'"));
  const std::string steps = load_with("task/opt/q1/t", put_int("task/opt/q1/t", std::numeric_limits<std::int64_t>::max()));
  CHECK_MESSAGE(contains(steps, "entry 'task/opt/q1': step count must be in [0, 4611686018427387904]"), steps);
  const std::string d = load_with("lirf/mean_d_star", [](lirf::CheckpointWriter& w) { w.put_scalar("lirf/mean_d_star", 1.5); });
  CHECK_MESSAGE(contains(d, "entry 'lirf/mean_d_star' must be a probability in [0, 1] (got 1.5)"), d);

  // An empty P or N is refused where its stage is kept, and N's only then.
  auto no_states = [](const char* key) { return [=](lirf::CheckpointWriter& w) { w.put(key, Eigen::MatrixXd(2, 0)); }; };
  const std::string p = load_with("P", no_states("P"));
  CHECK_MESSAGE(contains(p, "entry 'P' holds no states, but its stage is done (got 0)"), p);
  CHECK(contains(load_with("N", no_states("N")), "entry 'N' holds no states"));
  CHECK(load_with("N", no_states("N"), lirf::Stage::vice).empty());
  CHECK(load_with("task0/actor", [](lirf::CheckpointWriter& w) { w.put("task0/actor", lirf::Vector()); }, lirf::Stage::none)
            .empty());

  // A load that failed after it began to overwrite leaves a pipeline that refuses to go on.
  World env;
  TinyLirf torn(env, tiny_pipeline(5));
  load_with("N", no_states("N"));
  CHECK_THROWS_AS(torn.load(bad), lirf::Error);
  CHECK(torn.stages_done() == lirf::Stage::none);
  CHECK(contains(error_text([&] { torn.run(); }), "partly overwritten; build a new one"));
  CHECK(contains(error_text([&] { torn.load(good); }), "partly overwritten"));
  TinyLirf fresh(env, tiny_pipeline(5));
  CHECK_NOTHROW(fresh.load(good));
}

// ---- resume checks what it resumes ------------------------------------------------------------

// door_locking --seed 2 resumed seed 1's checkpoint and reported its networks as seed 2's: the
// seed was written but never compared, and no other setting was written at all.

namespace {
// The stage records of the checkpoint at `path`, by stage name.
std::string stage_record_text(const fs::path& path, const char* stage) {
  return lirf::CheckpointReader(path).get_string(std::string("lirf/config/") + stage);
}
}  // namespace

TEST_CASE("a pipeline checkpoint records each stage's configuration as readable key=value lines") {
  TempDir dir("reward_record");
  const auto path = dir.path / "run.ckpt";
  World env;
  auto cfg = tiny_pipeline(5);
  cfg.task.threads = 2;
  TinyLirf lirf(env, cfg);
  lirf.run(path);
  const std::string vice = stage_record_text(path, "vice");
  CHECK_MESSAGE(vice.rfind("lirf_version=" + std::string(lirf::version) + "\n", 0) == 0, vice);
  for (const char* line : {"\nseed=5\n", "\npositives=12\n", "\nvice_steps=240\n", "\nvice.reward=logit\n",
                           "\nvice.classifier.batch_size=32\n", "\nvice.train_every=4\n", "\ntask.actor_lr=0.001\n",
                           "\ntask.buffer_size=4000\n", "\ntask.target_entropy=nan\n", "\ntask.auto_alpha=true\n"})
    CHECK_MESSAGE(contains(vice, line), line);
  CHECK(!contains(vice, "threads"));  // bit-identical results either way: not part of the record
  CHECK(!contains(vice, "lirf_steps"));
  CHECK(!contains(vice, "probe."));
  const std::string negatives = stage_record_text(path, "negatives");
  CHECK(contains(negatives, "\nnegatives=6\nnegative_rollouts=sampled\n"));
  const std::string irf = stage_record_text(path, "irf");
  CHECK(contains(irf, "\nirf_steps=120\nreplace_destroyed_positives=false\n"));
  CHECK(contains(irf, "\nprobe.batch_size=32\n"));
  const std::string stage4 = stage_record_text(path, "lirf");
  for (const char* line : {"\nlirf_steps=240\n", "\ntask_reward.lambda=1000\n", "\ntask_reward.judge.verdict=final_frame\n",
                           "\ntask_reward.judge.threshold=0.5\n", "\nirf_refresh.every=0\n", "\nstart=fine_tune\n",
                           "\nlirf_task.batch_size=32\n"})
    CHECK_MESSAGE(contains(stage4, line), line);
  CHECK(!contains(stage4, "seed"));
  // Each record is what stage_record() says, and each line a key=value pair.
  CHECK(stage4 == lirf.stage_record(lirf::Stage::lirf).text());
  CHECK(lirf::ConfigRecord::parse(vice, "vice").lines().size() > 25);
}

TEST_CASE("a checkpoint from before a setting was added or removed resumes when that setting changes nothing") {
  // IrfRefreshConfig::reperformed_outcomes was added (true: what every earlier run did) and
  // SacConfig::exploration_correlation / exploration_octaves were removed (0: white noise, what
  // every run that did not set them had). A record written before either still resumes; one that
  // used the removed noise does not.
  TempDir dir("reward_neutral");
  const auto path = dir.path / "run.ckpt";
  World env;
  TinyLirf lirf(env, tiny_pipeline(1));
  lirf.run(path);
  REQUIRE(contains(stage_record_text(path, "lirf"), "\nirf_refresh.reperformed_outcomes=true\n"));
  auto as_before = [&](const std::string& correlation) {
    const auto old = dir.path / ("old_" + correlation + ".ckpt");
    fs::copy_file(path, old, fs::copy_options::overwrite_existing);
    edit_checkpoint(old, [&](const std::string& name, lirf::CheckpointWriter& w) {
      if (name.rfind("lirf/config/", 0) != 0) return false;
      std::string text = lirf::CheckpointReader(path).get_string(name);
      const std::string added = "irf_refresh.reperformed_outcomes=true\n";
      if (const auto at = text.find(added); at != std::string::npos) text.erase(at, added.size());
      text += "task.exploration_correlation=" + correlation + "\ntask.exploration_octaves=0\n";
      w.put_string(name, text);
      return true;
    });
    World e;
    TinyLirf resumed(e, tiny_pipeline(1));
    return error_text([&] { resumed.load(old); });
  };
  CHECK(as_before("0") == "<no lirf::Error>");
  CHECK(contains(as_before("0.9"), "task.exploration_correlation=0.9 in the checkpoint (got task.exploration_correlation=absent)"));
  // The stage's own key at another value is a difference as before.
  auto cfg = tiny_pipeline(1);
  cfg.irf_refresh.reperformed_outcomes = false;
  World e;
  TinyLirf other(e, cfg);
  CHECK(contains(error_text([&] { other.load(path); }), "irf_refresh.reperformed_outcomes=true in the checkpoint"));
}

TEST_CASE("resuming under another configuration is an error naming the first differing field") {
  TempDir dir("reward_mismatch");
  const auto path = dir.path / "run.ckpt";
  {
    World env;
    TinyLirf lirf(env, tiny_pipeline(1));
    lirf.run(path);
  }
  // load(path, last) on a fresh pipeline of `cfg`: "" or the error's text.
  auto resume = [&](const lirf::LirfPipelineConfig& cfg, lirf::Stage last = lirf::Stage::lirf) {
    World env;
    TinyLirf lirf(env, cfg);
    std::string text = error_text([&] { lirf.load(path, last); });
    if (text == "<no lirf::Error>") return std::string();
    // Refused before anything was overwritten: the pipeline can still run.
    CHECK(lirf.stages_done() == lirf::Stage::none);
    CHECK_NOTHROW(lirf.run_vice());
    return text;
  };
  CHECK(resume(tiny_pipeline(1)).empty());
  const std::string seed = resume(tiny_pipeline(2));
  CHECK_MESSAGE(contains(seed, "LirfPipeline::load(" + path.string() + "): stage 'vice' was produced under another "
                               "configuration, seed=1 in the checkpoint (got seed=2)"),
                seed);
  CHECK(contains(resume(tiny_pipeline(2), lirf::Stage::irf), "seed=1 in the checkpoint"));
  CHECK(resume(tiny_pipeline(2), lirf::Stage::none).empty());  // nothing kept, nothing to check

  auto changed = [](auto edit) {
    auto c = tiny_pipeline(1);
    edit(c);
    return c;
  };
  // Stage 4's own settings belong to stage 4: a redo of it takes new ones, a resume does not.
  const auto longer = changed([](auto& c) { c.lirf_steps = 480; });
  const std::string steps = resume(longer);
  CHECK_MESSAGE(contains(steps, "stage 'lirf' was produced under another configuration, lirf_steps=240 in the "
                                "checkpoint (got lirf_steps=480)"),
                steps);
  CHECK(resume(longer, lirf::Stage::irf).empty());
  for (auto edit : {+[](lirf::LirfPipelineConfig& c) { c.start = lirf::LirfStart::from_scratch; },
                    +[](lirf::LirfPipelineConfig& c) { c.task_reward.judge.threshold = 0.75f; },
                    +[](lirf::LirfPipelineConfig& c) { c.irf_refresh.every = 3; },
                    +[](lirf::LirfPipelineConfig& c) {
                      c.lirf_task = c.task;
                      c.lirf_task->actor_lr = 5e-4;
                    }}) {
    const auto c = changed(edit);
    CHECK(contains(resume(c), "stage 'lirf' was produced under another configuration"));
    CHECK(resume(c, lirf::Stage::irf).empty());
  }
  CHECK(contains(resume(changed([](auto& c) { c.lirf_task = c.task; c.lirf_task->actor_lr = 5e-4; })),
                 "lirf_task.actor_lr=0.001 in the checkpoint (got lirf_task.actor_lr=5e-04)"));
  // lirf_task set to task builds the same pi_T as lirf_task unset.
  CHECK(resume(changed([](auto& c) { c.lirf_task = c.task; })).empty());
  // An earlier stage's setting: refused wherever that stage is kept.
  const auto vice_steps = changed([](auto& c) { c.vice_steps = 300; });
  const std::string vice = resume(vice_steps, lirf::Stage::irf);
  CHECK_MESSAGE(contains(vice, "stage 'vice' was produced under another configuration, vice_steps=240 in the "
                               "checkpoint (got vice_steps=300)"),
                vice);
  CHECK(resume(vice_steps, lirf::Stage::none).empty());
  CHECK(contains(resume(changed([](auto& c) { c.task.batch_size = 64; })), "task.batch_size=32 in the checkpoint (got task.batch_size=64)"));
  CHECK(contains(resume(changed([](auto& c) { c.vice.classifier.mixup = false; })), "vice.classifier.mixup=true"));
  CHECK(contains(resume(changed([](auto& c) { c.negatives = 7; })), "stage 'negatives'"));
  CHECK(resume(changed([](auto& c) { c.negatives = 7; }), lirf::Stage::vice).empty());
  const auto probe = changed([](auto& c) { c.probe.critic_lr = 2e-3; });
  CHECK(contains(resume(probe), "stage 'irf' was produced under another configuration, probe.critic_lr=0.001"));
  CHECK(resume(probe, lirf::Stage::negatives).empty());
  // A setting that gives bit-identical results is not compared.
  CHECK(resume(changed([](auto& c) { c.task.threads = c.probe.threads = 2; })).empty());

  // matching_stages: what load(path, last) can keep under a configuration.
  auto matching = [&](const lirf::LirfPipelineConfig& cfg) {
    World env;
    TinyLirf lirf(env, cfg);
    return lirf.matching_stages(path);
  };
  CHECK(matching(tiny_pipeline(1)) == lirf::Stage::lirf);
  CHECK(matching(longer) == lirf::Stage::irf);
  CHECK(matching(probe) == lirf::Stage::negatives);
  CHECK(matching(changed([](auto& c) { c.negatives = 7; })) == lirf::Stage::vice);
  CHECK(matching(vice_steps) == lirf::Stage::none);
  CHECK(matching(tiny_pipeline(2)) == lirf::Stage::none);
  CHECK(resume(probe, matching(probe)).empty());

  // Another library version is another configuration; a record that is not key=value lines is refused.
  auto with_record = [&](const std::string& text) {
    edit_checkpoint(path, [&](const std::string& name, lirf::CheckpointWriter& w) {
      if (name != "lirf/config/vice") return false;
      w.put_string(name, text);
      return true;
    });
  };
  const std::string original = stage_record_text(path, "vice");
  std::string older = original;
  older.replace(0, older.find('\n'), "lirf_version=0.0.9");
  with_record(older);
  CHECK(contains(resume(tiny_pipeline(1)), "lirf_version=0.0.9 in the checkpoint (got lirf_version=" +
                                               std::string(lirf::version) + ")"));
  with_record("lirf_version\n");
  CHECK(contains(resume(tiny_pipeline(1)), "entry 'lirf/config/vice': configuration record: line 1 is not key=value"));
  with_record(original);
  CHECK(resume(tiny_pipeline(1)).empty());
}

TEST_CASE("a checkpoint without configuration records loads unchecked but for its seed") {
  TempDir dir("reward_unrecorded");
  const auto path = dir.path / "old.ckpt";
  World env;
  TinyLirf full(env, tiny_pipeline(5));
  full.run(path);
  // As today's main wrote it: no lirf/config/ entries.
  edit_checkpoint(path, [](const std::string& name, lirf::CheckpointWriter&) { return name.rfind("lirf/config/", 0) == 0; });
  REQUIRE(!lirf::CheckpointReader(path).has("lirf/config/vice"));
  World env2;
  TinyLirf old(env2, tiny_pipeline(5));
  old.load(path);
  CHECK(old.stages_done() == lirf::Stage::lirf);
  CHECK(learned_numbers(old.task_policy()) == learned_numbers(full.task_policy()));
  // What produced it is unknown: another setting is accepted...
  auto cfg = tiny_pipeline(5);
  cfg.vice_steps = 300;
  World env3;
  TinyLirf other(env3, cfg);
  CHECK_NOTHROW(other.load(path));
  // ...but its seed it does hold.
  World env4;
  TinyLirf seeded(env4, tiny_pipeline(6));
  CHECK(contains(error_text([&] { seeded.load(path); }), "stage 'vice' was produced under another configuration, "
                                                            "seed=5 in the checkpoint (got seed=6)"));
  // Saved again, the stages it loaded stay unrecorded; a stage run here is recorded.
  World env5;
  TinyLirf redo(env5, tiny_pipeline(5));
  redo.load(path, lirf::Stage::irf);
  redo.run(dir.path / "redone.ckpt");
  const lirf::CheckpointReader r(dir.path / "redone.ckpt");
  CHECK(!r.has("lirf/config/vice"));
  CHECK(!r.has("lirf/config/irf"));
  CHECK(r.get_string("lirf/config/lirf") == redo.stage_record(lirf::Stage::lirf).text());
  CHECK(learned_numbers(redo.task_policy()) == learned_numbers(full.task_policy()));
}

// A program that takes D alone (door_manual_irf) does not resume the run, so the run's
// configuration is not its to match: load() refused it, load_classifier takes D.
TEST_CASE("load_classifier takes stage 1's D from a checkpoint of any configuration") {
  TempDir dir("reward_take_d");
  World env;
  auto cfg = tiny_pipeline(4);
  cfg.vice_steps = 200;
  TinyLirf lirf(env, cfg);
  lirf.save(dir.path / "none.ckpt");
  lirf.run_vice();
  lirf.save(dir.path / "vice.ckpt");
  lirf::Rng rng(1);
  lirf::SuccessClassifier<TinyNet> d(lirf::ClassifierConfig{}, rng);
  CHECK(learned_numbers(d) != learned_numbers(lirf.vice().classifier()));
  CHECK(TinyLirf::load_classifier(dir.path / "vice.ckpt", d) == 4);
  CHECK(learned_numbers(d) == learned_numbers(lirf.vice().classifier()));
  CHECK(d.stats().updates == lirf.classifier().stats().updates);
  TinyLirf other(env, tiny_pipeline(4));
  CHECK(contains(error_text([&] { other.load(dir.path / "vice.ckpt"); }), "vice_steps=200 in the checkpoint"));
  CHECK(contains(error_text([&] { TinyLirf::load_classifier(dir.path / "none.ckpt", d); }),
                 "needs a checkpoint with stage 'vice' done (got none)"));
}

// ---- any learner that meets the concepts ------------------------------------------------------

namespace {

// A deliberately simple non-SAC learner: a linear policy tanh(W o + b), Gaussian exploration,
// and a trivial update (the bias steps along the last explored action, weighted by its reward).
// It need not learn the door: it shows the pipeline composes with an agent of its own Config.
struct LinearConfig {
  double step_size = 0.01;
  double noise = 0.3;
  void validate() const {
    lirf::require(step_size > 0 && std::isfinite(step_size), "LinearConfig", "step_size must be positive", step_size);
    lirf::require(noise >= 0 && std::isfinite(noise), "LinearConfig", "noise must be >= 0", noise);
  }
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(lirf::field_count<LinearConfig>() == 2);
    v("step_size", step_size);
    v("noise", noise);
  }
};

template <int O, int A>
class LinearAgent {
 public:
  using Config = LinearConfig;
  using Observation = Vec<O>;
  using Action = Vec<A>;

  LinearAgent(const Config& cfg, lirf::Rng& rng) : cfg_((cfg.validate(), cfg)), w_(lirf::Vector::Zero(A * (O + 1))) {
    for (Eigen::Index i = 0; i < w_.size(); ++i) w_[i] = static_cast<Scalar>(0.1 * rng.normal());
  }
  Action act(const Observation& o, lirf::Rng&, bool) const {
    const Eigen::Map<const lirf::Mat<A, O>> w(w_.data());
    const Eigen::Map<const Vec<A>> b(w_.data() + A * O);
    return (w * o + b).array().tanh().matrix();
  }
  Action collect_action(const Observation& o, lirf::Rng& rng) {
    Action a = act(o, rng, false);
    for (int i = 0; i < A; ++i)
      a[i] = std::clamp(a[i] + static_cast<Scalar>(cfg_.noise * rng.normal()), Scalar(-1), Scalar(1));
    return a;
  }
  void observe(const Observation&, const Action& a, Scalar r, const Observation&, bool) {
    last_action_ = a;
    last_reward_ = r;
  }
  void train_step(lirf::Rng&) {
    Eigen::Map<Vec<A>> b(w_.data() + A * O);
    b += static_cast<Scalar>(cfg_.step_size) * last_reward_ * last_action_;
    b = b.cwiseMax(Scalar(-3)).cwiseMin(Scalar(3));
    ++steps_;
  }
  long steps() const { return steps_; }

  template <class V>
  void visit_state(V&& v) {
    v("w", w_);
  }
  template <class V>
  void visit_optimisers(V&&) {}  // none: the update has no state of its own

 private:
  LinearConfig cfg_;
  lirf::Vector w_;
  Action last_action_ = Action::Zero();
  Scalar last_reward_ = 0;
  long steps_ = 0;
};

using LinearTask = LinearAgent<12, 2>;
using LinearProbe = LinearAgent<4, 1>;
using LinearLirf = lirf::LirfPipeline<World, LinearTask, TinyVice, LinearProbe>;
static_assert(lirf::PipelineAgentFor<LinearTask, World> && lirf::PipelineAgentFor<LinearProbe, lirf::ProbeOf<World>>);
static_assert(!lirf::WarmUpConfig<LinearConfig> && lirf::WarmUpConfig<lirf::SacConfig>);
static_assert(std::same_as<LinearLirf::Config, lirf::BasicLirfPipelineConfig<LinearConfig, LinearConfig>>);
static_assert(std::same_as<TinyLirf::Config, lirf::LirfPipelineConfig>);

LinearLirf::Config linear_pipeline() {
  LinearLirf::Config c;
  c.seed = 3;
  c.positives = 12;
  c.negatives = 6;
  c.vice_steps = 240;
  c.irf_steps = 120;
  c.lirf_steps = 240;
  c.vice.classifier.batch_size = 32;
  c.vice.train_every = 4;
  c.irf_refresh.every = 10;  // a learning critic of the agent's own kind
  c.irf_refresh.steps = 30;
  return c;
}

}  // namespace

TEST_CASE("a pipeline of non-SAC agents composes runs every stage and saves and loads") {
  TempDir dir("reward_linear");
  const auto path = dir.path / "linear.ckpt";
  World env;
  LinearLirf lirf(env, linear_pipeline());
  lirf.run(path);
  CHECK(lirf.stages_done() == lirf::Stage::lirf);
  CHECK(lirf.initial_task_policy().steps() == 240);
  CHECK(lirf.stage3_probe_policy().steps() == 120);
  CHECK(lirf.task_policy().steps() == 240);
  CHECK(lirf.negatives().size() == 6);
  CHECK(lirf.irf_report().episodes == 40);
  CHECK(lirf.task_reward_stats().episodes == 30);
  CHECK(lirf.refresh_stats().refreshes == 3);
  CHECK(lirf.probe_policy().steps() == 3 * 30);  // the refreshed copy learned on its own

  World env2;
  LinearLirf again(env2, linear_pipeline());
  again.load(path);
  CHECK(again.stages_done() == lirf::Stage::lirf);
  CHECK(learned_numbers(again.task_policy()) == learned_numbers(lirf.task_policy()));
  CHECK(learned_numbers(again.initial_task_policy()) == learned_numbers(lirf.initial_task_policy()));
  CHECK(learned_numbers(again.stage3_probe_policy()) == learned_numbers(lirf.stage3_probe_policy()));
  CHECK(learned_numbers(again.probe_policy()) == learned_numbers(lirf.probe_policy()));
  CHECK(again.positives() == lirf.positives());
  CHECK(again.task_reward_stats().mean_d_star == lirf.task_reward_stats().mean_d_star);
  CHECK(again.statistics() == lirf.statistics());

  // Stage 4 again from the loaded stage 3 gives the same pi_T as the unbroken run.
  World env3;
  LinearLirf redo(env3, linear_pipeline());
  redo.load(path, lirf::Stage::irf);
  redo.run();
  CHECK(learned_numbers(redo.task_policy()) == learned_numbers(lirf.task_policy()));

  // Skipping the warm-up needs a Config that has one.
  auto no_warm_up = linear_pipeline();
  no_warm_up.irf_refresh.warm_up = false;
  CHECK(contains(error_text([&] { LinearLirf(env, no_warm_up); }), "warm-up"));
}

TEST_CASE("pipeline statistics list the stage results that save and load write") {
  World env;
  TinyLirf lirf(env, tiny_pipeline());
  CHECK(lirf.statistics().empty());
  lirf.run_vice();
  lirf.run_negatives();
  lirf.run_irf();
  const auto stats = lirf.statistics();
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : stats)
      if (k == key) return v;
    FAIL("no statistic " << key);
    return -1.0;
  };
  CHECK(value("classifier/updates") == 60);
  CHECK(value("P") == 12);
  CHECK(value("N") == 6);
  CHECK(value("irf/episodes") == 40);
  CHECK(value("irf/positive_episodes") == 20);
  for (const auto& [k, v] : stats) CHECK_MESSAGE(k.rfind("lirf/", 0) != 0, k);  // stage 4 not done
}
