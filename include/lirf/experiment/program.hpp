#pragma once
// experiment_main<Task>(argc, argv, summary): a whole experiment program. It declares the
// protocol's options on one CommandLine, runs the protocol, prints the tables on stdout and then
// the summary line, and turns every error into one line and exit status 1 (run_program).
//
//   int main(int argc, char** argv) { return lirf::experiment_main<MyTask>(argc, argv, "what it does"); }
//
// `commit` is recorded in results.json: the source the program was built from (the bundled
// examples pass the one cmake/lirfGitCommit.cmake records at build time).
#include <cstdio>
#include <string>
#include <vector>

#include "lirf/experiment/protocol.hpp"
#include "lirf/io/cli.hpp"

namespace lirf {

// "10,100,1000" -> {10, 100, 1000}; lirf::Error naming `option` on anything else.
inline std::vector<double> parse_number_list(const std::string& text, const std::string& where,
                                             const std::string& option) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    out.push_back(parse_number<double>(std::string_view(text).substr(start, comma - start), where, option));
    start = comma + 1;
  }
  return out;
}

// Declares the protocol's options on `cli`, writing into `o`; `out` and `lambdas` receive the
// texts of --out and --ablate-lambda, `settings` those of --set, `show_config` --show-config.
inline void declare_experiment_options(CommandLine& cli, ExperimentOptions& o, std::string& out, std::string& lambdas,
                                       std::vector<std::string>& settings, bool& show_config) {
  cli.option("--seed", o.seed, "the run's seed; every stream derives from it", at_least<std::uint64_t>(0));
  cli.option("--out", out, "the run directory: checkpoint, curves.csv, results.md, results.json, times.json");
  cli.flag("--fresh", o.fresh, "ignore an existing checkpoint and start over");
  cli.choice("--redo", o.redo,
             {{"vice", Stage::vice}, {"negatives", Stage::negatives}, {"irf", Stage::irf}, {"lirf", Stage::lirf}},
             "run this stage and the later ones again, keeping the checkpoint's earlier stages");
  cli.choice("--until", o.until,
             {{"vice", Stage::vice}, {"negatives", Stage::negatives}, {"irf", Stage::irf}, {"lirf", Stage::lirf}},
             "the last stage to run; the evaluation then skips what needs a later one");
  cli.option("--scale", o.scale, "multiply every training budget (0.02 is a smoke run)", within(1e-6, 100.0));
  cli.option("--threads", o.threads, "threads per SAC update; the same numbers either way", within(1, 2));
  cli.option("--episodes", o.episodes, "evaluation episodes per method", within(1, 100'000));
  cli.flag("--gt", o.gt_state, "also train and evaluate the GT-state baseline");
  cli.choice("--gt-reward", o.gt_reward,
             {{"every-step", GroundTruthReward::When::every_step}, {"last-step", GroundTruthReward::When::last_step}},
             "the GT-state baseline is paid 1 after every step that ends in success, or only at the last step");
  cli.flag("--gaifo", o.gaifo, "also train and evaluate GAIfO from the scripted expert");
  cli.flag("--manual-irf", o.manual_irf, "also train and evaluate Manual IRF (the scripted probe)");
  cli.option("--lambda", o.lambda, "Eq. 2's weight of the interactive term (default: the task's)",
             within(0.0, 1e12));
  cli.choice("--verdict", o.verdict,
             {{"least", std::optional(IrfVerdict::least)}, {"final", std::optional(IrfVerdict::final_frame)}},
             "D* is the least D over pi_R's frames, or D(o*) as in the paper (default: the task's)");
  cli.option("--ablate-lambda", lambdas, "comma-separated lambdas: stage 4 again for each (e.g. 10,100,1000,10000)");
  cli.repeated("--set", "KEY=VALUE", settings,
               "set any field of the config by its key in --show-config (e.g. lirf_task.train_freq=2); "
               "applied last, not scaled by --scale");
  cli.flag("--show-config", show_config, "print the config these options give, one key=value a line, and stop");
}

template <ExperimentTask Task>
int experiment_main(int argc, char** argv, const std::string& summary, const std::string& commit = "unknown") {
  const std::string name(Task::name);
  return run_program(name, [&]() -> int {
    ExperimentOptions o;
    o.commit = commit;
    std::string out = name + "_out", lambdas;
    std::vector<std::string> settings;
    bool show_config = false;
    CommandLine cli(name, summary);
    declare_experiment_options(cli, o, out, lambdas, settings, show_config);
    if (!cli.parse(argc, argv)) return 0;
    o.out = out;
    if (!lambdas.empty()) o.lambdas = parse_number_list(lambdas, name, "--ablate-lambda");
    for (const std::string& s : settings) o.settings.push_back(split_setting(s, "--set"));
    if (show_config) {
      std::fputs(config_record(experiment_config<Task>(o)).text().c_str(), stdout);
      return 0;
    }
    const ExperimentResults r = run_experiment<Task>(o);
    std::printf("%s\n%s\n", results_markdown(r).c_str(), summary_line(r).c_str());
    return 0;
  });
}

}  // namespace lirf
