// The experiment protocol (lirf/experiment/): its run directory, resuming, and its errors, on the
// toy MiniDoor task (what it learns is not checked here; test_reward_learning.cpp does that).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "lirf/experiment/program.hpp"
#include "support/reward_fixtures.hpp"

namespace {

using namespace reward_test;

// A task of the kind the bundled programs define, on the toy world: the tiny pipeline, a
// scripted probe for Manual IRF, and an expert for GAIfO that shuts the door and turns the
// latch back towards the window.
struct MiniDoorTask {
  using Pipeline = TinyLirf;
  static constexpr const char* name = "mini_door";
  static Pipeline::Config config(const lirf::ExperimentOptions& o) {
    auto c = tiny_pipeline();
    c.vice_steps = lirf::scaled(c.vice_steps, o.scale);
    c.irf_steps = lirf::scaled(c.irf_steps, o.scale);
    c.lirf_steps = lirf::scaled(c.lirf_steps, o.scale);
    return c;
  }
  using ScriptedProbe = lirf::OnNewestFrame<PullProbe, 4>;
  struct Expert {
    World::Action operator()(const World&, lirf::Rng&) const { return World::Action(1, -1); }
  };
};
static_assert(lirf::ExperimentTask<MiniDoorTask>);

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

lirf::ExperimentOptions options(const fs::path& out) {
  lirf::ExperimentOptions o;
  o.out = out;
  o.episodes = 8;
  o.threads = 1;
  return o;
}

}  // namespace

TEST_CASE("an experiment writes its run directory, and the same seed writes the same bytes") {
  TempDir dir("experiment_same");
  const auto a = lirf::run_experiment<MiniDoorTask>(options(dir.path / "a"));
  const auto b = lirf::run_experiment<MiniDoorTask>(options(dir.path / "b"));
  for (const char* f : {"results.md", "results.json", "curves.csv", "mini_door.ckpt"})
    CHECK_MESSAGE(bytes(dir.path / "a" / f) == bytes(dir.path / "b" / f), f);
  CHECK(fs::exists(dir.path / "a" / "times.json"));
  // Times are only in times.json and in the summary line's last field.
  CHECK(bytes(dir.path / "a" / "results.json").find("seconds") == std::string::npos);
  CHECK(bytes(dir.path / "a" / "results.md").find("seconds") == std::string::npos);
  auto without_seconds = [](std::string s) { return s.substr(0, s.rfind(" seconds=")); };
  CHECK(without_seconds(lirf::summary_line(a)) == without_seconds(lirf::summary_line(b)));
  CHECK(lirf::summary_line(a).rfind("mini_door vice=", 0) == 0);
  CHECK(contains(lirf::summary_line(a), " gaifo=- manual_irf=- gt=- "));
  const std::string json = bytes(dir.path / "a" / "results.json");
  CHECK(contains(json, "\"schema\": \"lirf-experiment-1\""));
  CHECK(contains(json, "\"seed\": 1,"));  // the options' seed, not the task config's
}

TEST_CASE("a run killed after a stage resumes to the same bytes as an uninterrupted one") {
  TempDir dir("experiment_resume");
  lirf::run_experiment<MiniDoorTask>(options(dir.path / "whole"));
  auto cut = options(dir.path / "cut");
  cut.until = lirf::Stage::irf;  // as if killed during stage 4: its checkpoint holds stages 1-3
  lirf::run_experiment<MiniDoorTask>(cut);
  {
    // A kill also leaves rows written after the last checkpoint: a whole stage-4 row (it will be
    // written again) and a torn one (no line end).
    std::ofstream curve(dir.path / "cut" / "curves.csv", std::ios::app | std::ios::binary);
    curve << "4,1,3,0.5\n4,2,1";
  }
  lirf::run_experiment<MiniDoorTask>(options(dir.path / "cut"));
  for (const char* f : {"results.md", "results.json", "curves.csv", "mini_door.ckpt"})
    CHECK_MESSAGE(bytes(dir.path / "whole" / f) == bytes(dir.path / "cut" / f), f);
}

TEST_CASE("a resumed run keeps the earlier stages' curve rows") {
  TempDir dir("experiment_curves");
  auto cut = options(dir.path);
  cut.until = lirf::Stage::vice;
  lirf::run_experiment<MiniDoorTask>(cut);
  const std::string after_vice = bytes(dir.path / "curves.csv");
  REQUIRE(contains(after_vice, "\n1,"));
  lirf::run_experiment<MiniDoorTask>(options(dir.path));
  const std::string all = bytes(dir.path / "curves.csv");
  CHECK(all.rfind(after_vice, 0) == 0);  // stage 1's rows first, unchanged
  CHECK(contains(all, "\n3,"));
  CHECK(contains(all, "\n4,"));
}

TEST_CASE("baselines and the lambda ablation run and change no other figure") {
  TempDir dir("experiment_baselines");
  auto plain = options(dir.path / "plain");
  auto more = options(dir.path / "more");
  more.gt_state = more.gaifo = more.manual_irf = true;
  more.lambdas = {0, 1000};
  const auto p = lirf::run_experiment<MiniDoorTask>(plain);
  const auto m = lirf::run_experiment<MiniDoorTask>(more);
  CHECK(m.gt_state.has_value());
  CHECK(m.gaifo.has_value());
  CHECK(m.manual_irf.has_value());
  REQUIRE(m.lambda_ablation.size() == 2);
  CHECK(m.lambda_ablation[1].lambda == 1000);
  CHECK(m.vice == p.vice);
  CHECK(m.lirf == p.lirf);
  CHECK(m.verify.success_rate == p.verify.success_rate);
  CHECK(m.irf.accuracy == p.irf.accuracy);
  CHECK(m.gaifo_demonstrations == m.irf_report.positive_episodes);
  CHECK_FALSE(contains(bytes(dir.path / "plain" / "results.json"), "gt_reward"));
  CHECK(contains(bytes(dir.path / "more" / "results.json"), "\"gt_reward\": \"every_step\""));
}

TEST_CASE("Manual IRF's task policy starts where stage 4's does: pi_T^0 when fine-tuning") {
  for (const auto start : {lirf::LirfStart::fine_tune, lirf::LirfStart::from_scratch}) {
    auto cfg = MiniDoorTask::config(options("x"));
    cfg.start = start;
    World world;
    TinyLirf p(world, cfg);
    p.run_vice();
    lirf::Rng rng(3);
    TinyLirf::TaskAgentType agent(cfg.stage4_task(), rng);
    lirf::start_as_stage4(p, cfg, agent);
    std::vector<lirf::Vector> theirs, ours;
    p.initial_task_policy().visit_state([&](const char*, lirf::ParamsRef v) { theirs.emplace_back(v); });
    agent.visit_state([&](const char*, lirf::ParamsRef v) { ours.emplace_back(v); });
    REQUIRE(theirs.size() == ours.size());
    bool same = true;
    for (std::size_t i = 0; i < ours.size(); ++i) same = same && ours[i] == theirs[i];
    CHECK(same == (start == lirf::LirfStart::fine_tune));
  }
}

TEST_CASE("the GT-state baseline paid at the last step only is its own run, recorded as such") {
  TempDir dir("experiment_gt_last");
  auto every = options(dir.path / "every");
  auto last = options(dir.path / "last");
  every.gt_state = last.gt_state = true;
  last.gt_reward = lirf::GroundTruthReward::When::last_step;
  const auto e = lirf::run_experiment<MiniDoorTask>(every);
  const auto l = lirf::run_experiment<MiniDoorTask>(last);
  REQUIRE(e.gt_state.has_value());
  REQUIRE(l.gt_state.has_value());
  CHECK(l.lirf == e.lirf);  // nothing else changes
  CHECK(contains(bytes(dir.path / "last" / "results.json"), "\"gt_reward\": \"last_step\""));
  // A different reward gives a different learning curve for the baseline's stage.
  CHECK(bytes(dir.path / "last" / "curves.csv") != bytes(dir.path / "every" / "curves.csv"));
}

TEST_CASE("an unwritable result is an error naming its path") {
  TempDir dir("experiment_unwritable");
  fs::create_directories(dir.path / "results.md" / "in_the_way");  // a directory where the file goes
  const std::string e = error_text([&] { lirf::run_experiment<MiniDoorTask>(options(dir.path)); });
  CHECK(contains(e, (dir.path / "results.md").string()));
}

TEST_CASE("experiment options are checked") {
  auto o = options("");
  o.lambdas = {10};
  CHECK(contains(error_text([&] { o.validate(); }), "needs a run directory"));
  o = options("x");
  o.scale = 0;
  CHECK(contains(error_text([&] { o.validate(); }), "scale must be in (0, 100] (got 0)"));
  o = options("x");
  o.until = lirf::Stage::none;
  CHECK(contains(error_text([&] { o.validate(); }), "until must be a stage"));
  CHECK(contains(error_text([] { lirf::scaled(1'000'000, 1e12); }), "too large"));
  o = options("x");
  o.gt_reward = lirf::GroundTruthReward::When::last_step;  // GT-state not run: nothing to pay
  CHECK(contains(error_text([&] { o.validate(); }), "applies to the GT-state baseline"));
  o.gt_state = true;
  CHECK(error_text([&] { o.validate(); }) == "<no lirf::Error>");
}

TEST_CASE("the option parser names the option and the value") {
  lirf::ExperimentOptions o;
  std::string out, lambdas;
  std::vector<std::string> settings;
  bool show_config = false;
  lirf::CommandLine cli("prog", "a test");
  lirf::declare_experiment_options(cli, o, out, lambdas, settings, show_config);
  auto parse = [&](std::vector<const char*> args) {
    args.insert(args.begin(), "prog");
    return error_text([&] { cli.parse(static_cast<int>(args.size()), args.data()); });
  };
  CHECK(parse({"--scale", "abc"}) == "prog: --scale needs a number (got abc)");
  CHECK(parse({"--scale", "inf"}) == "prog: --scale must be finite (got inf)");
  CHECK(parse({"--threads", "0"}) == "prog: --threads must be in [1, 2] (got 0)");
  CHECK(parse({"--seed", "1e23"}) == "prog: --seed needs an integer (got 1e23)");
  CHECK(parse({"--bogus"}) == "prog: unknown option (--help lists them) (got --bogus)");
  CHECK(parse({"--out"}) == "prog: --out needs a value");
  CHECK(parse({"--out", ""}) == "prog: --out must not be empty (got '')");
  CHECK(parse({"--redo", "stage5"}) == "prog: --redo needs one of vice|negatives|irf|lirf (got stage5)");
  CHECK(parse({"--seed", "3", "--redo", "irf", "--verdict", "final", "--lambda", "10"}) == "<no lirf::Error>");
  CHECK(o.seed == 3);
  CHECK(o.redo == lirf::Stage::irf);
  CHECK(o.verdict == lirf::IrfVerdict::final_frame);
  CHECK(o.lambda == 10.0);
  CHECK(parse({"--gt", "--gt-reward", "last-step"}) == "<no lirf::Error>");
  CHECK(o.gt_reward == lirf::GroundTruthReward::When::last_step);
  CHECK(parse({"--gt-reward", "final"}) == "prog: --gt-reward needs one of every-step|last-step (got final)");
  // --set may be given more than once; every other option keeps its last value.
  CHECK(parse({"--set", "lirf_steps=5", "--set", "task.batch_size=8", "--show-config"}) == "<no lirf::Error>");
  CHECK(settings == std::vector<std::string>{"lirf_steps=5", "task.batch_size=8"});
  CHECK(show_config);
  CHECK(parse({"--set"}) == "prog: --set needs a value");
  CHECK(error_text([] { lirf::split_setting("lirf_steps", "prog: --set"); }) ==
        "prog: --set: a setting is key=value (e.g. lirf_task.train_freq=2) (got lirf_steps)");
  CHECK(error_text([] { lirf::split_setting("=5", "prog: --set"); }) ==
        "prog: --set: a setting is key=value (e.g. lirf_task.train_freq=2) (got =5)");
  CHECK(lirf::split_setting("a.b=c=d", "w") == std::pair<std::string, std::string>{"a.b", "c=d"});
  CHECK(contains(error_text([] { lirf::parse_number_list("10,x", "prog", "--ablate-lambda"); }),
                 "--ablate-lambda needs a number (got x)"));
  CHECK(lirf::parse_number_list("10,100", "prog", "--ablate-lambda") == std::vector<double>{10, 100});
}

TEST_CASE("run_program turns every exception into one line and status 1") {
  CHECK(lirf::run_program("p", [] { return 0; }) == 0);
  CHECK(lirf::run_program("p", []() -> int { throw lirf::Error("p", "bad", "x"); }) == 1);
  CHECK(lirf::run_program("p", []() -> int { throw std::bad_alloc(); }) == 1);
  CHECK(lirf::run_program("p", []() -> int { throw std::runtime_error("boom"); }) == 1);
  CHECK(lirf::run_program("p", []() -> int { throw 42; }) == 1);
}

TEST_CASE("a setting reaches any field of the config by its record key, and every bad one is named") {
  auto c = tiny_pipeline();
  const std::string w = "prog: --set";
  lirf::set_config_field(c, "lirf_steps", "1234", w);
  lirf::set_config_field(c, "task.train_freq", "2", w);
  lirf::set_config_field(c, "task_reward.judge.threshold", "0.25", w);
  lirf::set_config_field(c, "task_reward.judge.verdict", "least", w);
  lirf::set_config_field(c, "vice.classifier.mixup", "false", w);
  lirf::set_config_field(c, "task.target_entropy", "-3.5", w);
  lirf::set_config_field(c, "start", "from_scratch", w);
  lirf::set_config_field(c, "task.threads", "2", w);  // same_results: settable, never recorded
  CHECK(c.lirf_steps == 1234);
  CHECK(c.task.train_freq == 2);
  CHECK(c.probe.train_freq == 1);  // only the field named
  CHECK(c.task_reward.judge.threshold == doctest::Approx(0.25));
  CHECK(c.task_reward.judge.verdict == lirf::IrfVerdict::least);
  CHECK_FALSE(c.vice.classifier.mixup);
  CHECK(c.task.target_entropy == -3.5);
  CHECK(c.start == lirf::LirfStart::from_scratch);
  CHECK(c.task.threads == 2);

  CHECK(error_text([&] { lirf::set_config_field(c, "batch_size", "8", w); }) ==
        "prog: --set: no setting 'batch_size'; did you mean vice.classifier.batch_size, task.batch_size, "
        "lirf_task.batch_size, probe.batch_size? (got 8)");
  CHECK(error_text([&] { lirf::set_config_field(c, "nope", "8", w); }) ==
        "prog: --set: no setting 'nope' (--show-config lists them) (got 8)");
  CHECK(error_text([&] { lirf::set_config_field(c, "lirf_steps", "1e5", w); }) ==
        "prog: --set: lirf_steps needs an integer (got 1e5)");
  CHECK(error_text([&] { lirf::set_config_field(c, "task.auto_alpha", "yes", w); }) ==
        "prog: --set: task.auto_alpha needs true or false (got yes)");
  CHECK(error_text([&] { lirf::set_config_field(c, "start", "later", w); }) ==
        "prog: --set: start needs one of fine_tune|from_scratch (got later)");
  CHECK(error_text([&] { lirf::set_config_field(c, "task", "3", w); }) ==
        "prog: --set: 'task' is a group of settings: set one of its fields (task.<field>) (got 3)");
  // This config has no lirf_task, so stage 4 trains with `task`'s: lirf_task.* is that config
  // under another name, and setting it would change stage 1 as well.
  CHECK(error_text([&] { lirf::set_config_field(c, "lirf_task.batch_size", "8", w); }) ==
        "prog: --set: 'lirf_task' is not a config of its own here: it stands for 'task' (set task.<field>, which "
        "changes both) (got lirf_task.batch_size)");
  c.lirf_task = c.task;
  lirf::set_config_field(c, "lirf_task.batch_size", "8", w);
  CHECK(c.lirf_task->batch_size == 8);
  CHECK(c.task.batch_size != 8);
  // Every line of the config's record (lirf_task now its own) reads back as a setting and changes nothing.
  const lirf::ConfigRecord before = lirf::config_record(c);
  REQUIRE(before.lines().size() > 40);
  auto copy = c;
  for (const auto& l : before.lines()) lirf::set_config_field(copy, l.key, l.value, w);
  CHECK(lirf::config_record(copy).text() == before.text());
}

TEST_CASE("settings apply after the options, are recorded in results.json and checked on resume") {
  TempDir dir("experiment_settings");
  auto o = options(dir.path);
  o.until = lirf::Stage::vice;
  o.settings = {{"vice_steps", "100"}, {"task.batch_size", "16"}};
  o.scale = 0.5;  // scales the task's budgets, not a setting's
  const auto cfg = lirf::experiment_config<MiniDoorTask>(o);
  CHECK(cfg.vice_steps == 100);
  CHECK(cfg.irf_steps == lirf::scaled(tiny_pipeline().irf_steps, 0.5));
  CHECK(cfg.task.batch_size == 16);
  lirf::run_experiment<MiniDoorTask>(o);
  CHECK(contains(bytes(dir.path / "results.json"), "\"set.vice_steps\": \"100\""));
  // The checkpoint records the whole config, so another value of a setting is another run.
  o.settings[1].second = "8";
  CHECK(contains(error_text([&] { lirf::run_experiment<MiniDoorTask>(o); }), "task.batch_size"));
  o.settings = {{"seed", "3"}};
  CHECK(contains(error_text([&] { o.validate(); }), "the seed is set by the seed option"));
  o.settings = {{"task.batch_size", "0"}};
  o.fresh = true;
  CHECK(contains(error_text([&] { lirf::experiment_config<MiniDoorTask>(o); }), "batch_size must be positive"));
}
