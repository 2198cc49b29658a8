#pragma once
// write_sweep_report(root): report.md and report.csv from a sweep's run directories alone, and
// PNG plots through gnuplot when it is installed. It reads ROOT/<world>/<options>/seed-NNNN/
// (results.json, curves.csv) and ROOT/grid.txt when the sweep wrote one, so that cells the grid
// asks for but that have not finished are marked as missing rather than left out.
//
// For every option group (e.g. scale-1) it prints the paper's Table 1 (success per world and
// method), Table 2 (IRF accuracy), the lambda table (door locking's --ablate-lambda rows) and the
// door-closing table, each cell beside the paper's figure (paper_figures.hpp), with the seeds'
// mean ± sample std, the interquartile mean and 95% stratified bootstrap intervals
// (statistics.hpp), and the number of seeds found against the number expected. Table 1 ends with
// each method's IQM over the worlds, the aggregate rliable recommends.
//
// Plots, per option group and world: success against the verify budget (the paper's Fig. 6),
// learning curves per stage with a band over seeds, and the IRF's training return. Every file is
// written atomically; gnuplot draws to a temporary that is renamed when it has finished.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <tuple>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/experiment/grid.hpp"
#include "lirf/experiment/paper_figures.hpp"
#include "lirf/experiment/statistics.hpp"
#include "lirf/io/json.hpp"
#include "lirf/io/process.hpp"
#include "lirf/io/text_file.hpp"

namespace lirf {

// One seed's run directory, finished or not.
struct RunRecord {
  std::string world, options;
  std::uint64_t seed = 0;
  std::filesystem::path dir;
  std::optional<JsonValue> results;  // absent: not finished (or unreadable)
  std::optional<SweepCell> cell;     // the grid's cell, when grid.txt names this run
};

struct ReportOptions {
  std::filesystem::path root;  // the sweep's run directories
  std::filesystem::path out;   // where report.md, report.csv and plots/ go (default: root)
  bool plots = true;           // draw PNGs when gnuplot is found
  int replicates = 50'000;     // bootstrap replicates per interval (rliable's default)
};

namespace report_detail {
namespace fs = std::filesystem;

inline std::string fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// Every run directory under root, and the ones grid.txt expects but that do not exist yet.
inline std::vector<RunRecord> read_runs(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw Error("reproduce --report", "not a directory", root.string());
  std::map<std::tuple<std::string, std::string, std::uint64_t>, RunRecord> found;
  for (const auto& world : fs::directory_iterator(root)) {
    if (!world.is_directory() || world.path().filename() == "plots") continue;
    for (const auto& group : fs::directory_iterator(world.path())) {
      if (!group.is_directory()) continue;
      for (const auto& seed_dir : fs::directory_iterator(group.path())) {
        const std::string name = seed_dir.path().filename().string();
        if (!seed_dir.is_directory() || name.rfind("seed-", 0) != 0) continue;
        RunRecord r;
        r.world = world.path().filename().string();
        r.options = group.path().filename().string();
        r.seed = parse_number<std::uint64_t>(name.substr(5), seed_dir.path().string(), "the seed in the name");
        r.dir = seed_dir.path();
        const fs::path json = r.dir / "results.json";
        if (fs::exists(json, ec) && fs::exists(r.dir / "times.json", ec)) {
          try {
            r.results = parse_json(read_text_file(json), json.string());
          } catch (const Error&) {
            r.results.reset();  // counted as not finished
          }
        }
        found[{r.world, r.options, r.seed}] = std::move(r);
      }
    }
  }
  if (fs::exists(root / "grid.txt", ec)) {
    SweepGrid g;
    read_grid_text(g, read_text_file(root / "grid.txt"), (root / "grid.txt").string());
    for (const SweepCell& c : g.cells()) {
      RunRecord r;
      r.world = c.world;
      r.options = c.dir.parent_path().filename().string();
      r.seed = c.seed;
      r.dir = root / c.dir;
      auto [it, added] = found.try_emplace({r.world, r.options, r.seed}, std::move(r));
      it->second.cell = c;
    }
  }
  std::vector<RunRecord> out;
  for (auto& [key, r] : found) out.push_back(std::move(r));
  return out;
}

// A figure of one run, NaN when the run lacks it.
using Extract = double (*)(const JsonValue&, const std::string& method);
inline double success_of(const JsonValue& j, const std::string& m) { return j["success"][m].number_or(NAN); }
inline double irf_accuracy_of(const JsonValue& j, const std::string&) { return j["irf"]["accuracy"].number_or(NAN); }
// Whether a run was asked for the figure: the grid's cell says so for baselines and ablation
// lambdas; every run measures the rest, and a run the grid does not name may have anything.
inline bool asked_for(const RunRecord& run, const std::string& table, const std::string& method) {
  if (!run.cell) return true;
  if (table == "lambda") {
    for (double l : run.cell->ablate_lambdas)
      if (grid_detail::number_text(l) == method) return true;
    return false;
  }
  const SweepMethod* m = find_sweep_method(method);
  if (m == nullptr || m->flag.empty()) return true;
  return std::find(run.cell->methods.begin(), run.cell->methods.end(), method) != run.cell->methods.end();
}

inline double lambda_lirf_of(const JsonValue& j, const std::string& lambda) {
  for (const JsonValue& row : j["lambda_ablation"].items())
    if (grid_detail::number_text(row["lambda"].number_or(NAN)) == lambda) return row["lirf"].number_or(NAN);
  return NAN;
}

struct Row {
  std::string table, options, world, method, label;
  std::optional<PaperFigure> paper;
  std::size_t expected = 0;
  std::vector<double> values;  // one per seed that has the figure
  SeedStatistics stats;
};

inline std::string paper_text(const std::optional<PaperFigure>& p) {
  if (!p) return "-";
  return fixed(p->mean, 3) + (std::isnan(p->spread) ? "" : " ± " + fixed(p->spread, 3));
}

class Builder {
 public:
  Builder(const std::vector<RunRecord>& runs, int replicates) : runs_(runs), replicates_(replicates) {}

  Row row(const std::string& table, const std::string& options, const std::string& world, const std::string& method,
          const std::string& label, Extract extract) const {
    Row r{table, options, world, method, label, paper_figure(table, world, method), 0, {}, {}};
    for (const RunRecord& run : runs_) {
      if (run.world != world || run.options != options) continue;
      const double v = run.results ? extract(*run.results, method) : NAN;
      if (std::isfinite(v)) r.values.push_back(v);
      if (std::isfinite(v) || asked_for(run, table, method)) ++r.expected;
    }
    Rng rng(derive_seed(0x5eedULL, table + "/" + options + "/" + world + "/" + method));
    if (!r.values.empty()) r.stats = seed_statistics({r.values}, rng, replicates_);
    return r;
  }

  // IQM over worlds (stratified: seeds resampled within each world) of the rows of one method.
  Row aggregate(const std::vector<Row>& rows, const std::string& options, const std::string& method,
                const std::string& label) const {
    Row a{"table1_aggregate", options, "all worlds", method, label, std::nullopt, 0, {}, {}};
    std::vector<std::vector<double>> by_world;
    for (const Row& r : rows)
      if (r.method == method) {
        a.expected += r.expected;
        if (!r.values.empty()) by_world.push_back(r.values);
        a.values.insert(a.values.end(), r.values.begin(), r.values.end());
      }
    Rng rng(derive_seed(0x5eedULL, "aggregate/" + options + "/" + method));
    if (!by_world.empty()) a.stats = seed_statistics(by_world, rng, replicates_);
    return a;
  }

 private:
  const std::vector<RunRecord>& runs_;
  int replicates_;
};

inline std::string markdown_table(const std::vector<Row>& rows, const std::string& what) {
  std::string t = "| world | " + what + " | paper | mean ± std | IQM [95% CI] | mean's 95% CI | seeds |\n";
  t += "|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const auto& s = r.stats;
    const std::string seeds = std::to_string(r.values.size()) + "/" + std::to_string(r.expected);
    if (r.values.empty()) {
      t += "| " + r.world + " | " + r.label + " | " + paper_text(r.paper) + " | " +
           (r.expected > 0 ? "**missing**" : "**missing** (no run asked for it)") + " | | | " + seeds + " |\n";
      continue;
    }
    t += "| " + r.world + " | " + r.label + " | " + paper_text(r.paper) + " | " + fixed(s.mean) +
         (std::isnan(s.std) ? "" : " ± " + fixed(s.std)) + " | " + fixed(s.iqm) + " [" + fixed(s.iqm_ci.lo) + ", " +
         fixed(s.iqm_ci.hi) + "] | [" + fixed(s.mean_ci.lo) + ", " + fixed(s.mean_ci.hi) + "] | " + seeds +
         (r.values.size() < r.expected ? " (incomplete)" : "") + " |\n";
  }
  return t;
}

inline std::string csv_number(double v) { return std::isfinite(v) ? grid_detail::number_text(v) : ""; }

inline std::string csv_rows(const std::vector<Row>& rows) {
  std::string t;
  for (const Row& r : rows) {
    const auto& s = r.stats;
    t += r.table + "," + r.options + "," + r.world + "," + r.method + "," +
         (r.paper ? csv_number(r.paper->mean) : "") + "," + (r.paper ? csv_number(r.paper->spread) : "") + "," +
         std::to_string(r.values.size()) + "," + std::to_string(r.expected) + "," + csv_number(s.mean) + "," +
         csv_number(s.std) + "," + csv_number(s.iqm) + "," + csv_number(s.iqm_ci.lo) + "," +
         csv_number(s.iqm_ci.hi) + "," + csv_number(s.mean_ci.lo) + "," + csv_number(s.mean_ci.hi) + "\n";
  }
  return t;
}

// ---- plots ---------------------------------------------------------------------------------
// Single-quoted for gnuplot, where a quote inside is written twice.
inline std::string gp_text(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

// Mean and mean ± std over seeds of per-seed series, point by point (a point missing in a seed
// is left out of that point's statistics): the rows of a band's data file, `x mean lo hi n`.
inline std::string band_rows(const std::vector<std::vector<std::pair<double, double>>>& per_seed) {
  std::map<double, std::vector<double>> at;
  for (const auto& series : per_seed)
    for (const auto& [x, y] : series) at[x].push_back(y);
  std::string t;
  for (const auto& [x, ys] : at) {
    const double m = mean_of(ys), sd = ys.size() > 1 ? sample_std(ys) : 0;
    t += grid_detail::number_text(x) + " " + grid_detail::number_text(m) + " " + grid_detail::number_text(m - sd) +
         " " + grid_detail::number_text(m + sd) + " " + std::to_string(ys.size()) + "\n";
  }
  return t;
}

// A seed's curves.csv as (return, step) pairs per stage code; none when it has none.
inline std::map<int, std::vector<std::pair<double, long>>> read_curves(const fs::path& csv) {
  std::map<int, std::vector<std::pair<double, long>>> stages;  // stage -> (return, step)
  std::error_code ec;
  if (!fs::exists(csv, ec)) return stages;
  std::istringstream in(read_text_file(csv));
  std::string line;
  std::getline(in, line);  // header: stage,episode,step,return
  while (std::getline(in, line)) {
    int stage = 0;
    long episode = 0, step = 0;
    double ret = 0;
    if (std::sscanf(line.c_str(), "%d,%ld,%ld,%lf", &stage, &episode, &step, &ret) == 4)
      stages[stage].emplace_back(ret, step);
  }
  return stages;
}

inline std::string stage_title(int code) {
  switch (code) {
    case 1: return "stage 1: VICE";
    case 2: return "stage 2: negatives";
    case 3: return "stage 3: IRF";
    case 4: return "stage 4: LIRF";
    case 5: return "GT-state";
    case 6: return "GAIfO";
    case 7: return "Manual IRF";
    default: return "LIRF, lambda ablation run " + std::to_string(code - 10 + 1);
  }
}

class Plotter {
 public:
  Plotter(fs::path dir, fs::path gnuplot) : dir_(std::move(dir)), gnuplot_(std::move(gnuplot)) {}

  // A figure of bands, one panel per entry of `panels` ((title, data rows)), drawn to NAME.png.
  // Returns the file name, or "" if gnuplot failed.
  std::string bands(const std::string& name, const std::string& xlabel, const std::string& ylabel,
                    const std::vector<std::pair<std::string, std::string>>& panels) {
    std::string gp = "set terminal pngcairo size " + std::to_string(panels.size() > 1 ? 1200 : 800) + "," +
                     std::to_string(panels.size() > 2 ? 900 : 500) + " noenhanced\n";
    gp += "set output " + gp_text((dir_ / (name + ".png.partial")).string()) + "\n";
    if (panels.size() > 1)
      gp += "set multiplot layout " + std::to_string((panels.size() + 1) / 2) + ",2\n";
    for (std::size_t i = 0; i < panels.size(); ++i) {
      const fs::path data = dir_ / (name + "_" + std::to_string(i) + ".dat");
      write_text_file(data, panels[i].second);
      gp += "set title " + gp_text(panels[i].first) + "\nset xlabel " + gp_text(xlabel) + "\nset ylabel " +
            gp_text(ylabel) + "\nset key bottom right\n";
      gp += "plot " + gp_text(data.string()) + " using 1:3:4 with filledcurves fc rgb '#b8c8f0' title 'mean ± std over seeds', " +
            gp_text(data.string()) + " using 1:2 with lines lw 2 lc rgb '#1f3f9f' title 'mean'\n";
    }
    if (panels.size() > 1) gp += "unset multiplot\n";
    gp += "set output\n";
    return draw(name, gp);
  }

  // Two bands on one axis (Fig. 6: LIRF+Verify at 0.5 and at the calibrated threshold).
  std::string budget(const std::string& name, const std::string& title, const std::string& at_half,
                     const std::string& calibrated) {
    const fs::path a = dir_ / (name + "_half.dat"), b = dir_ / (name + "_calibrated.dat");
    write_text_file(a, at_half);
    write_text_file(b, calibrated);
    std::string gp = "set terminal pngcairo size 800,500 noenhanced\n";
    gp += "set output " + gp_text((dir_ / (name + ".png.partial")).string()) + "\n";
    gp += "set title " + gp_text(title) + "\nset xlabel 'verify budget: at most k perform-verify iterations'\n";
    gp += "set ylabel 'success'\nset yrange [0:1]\nset xrange [1:*]\nset key bottom right\n";
    gp += "plot " + gp_text(a.string()) + " using 1:3:4 with filledcurves fc rgb '#b8c8f0' notitle, " +
          gp_text(a.string()) + " using 1:2 with linespoints lw 2 lc rgb '#1f3f9f' title 'LIRF+Verify (D* > 0.5)', " +
          gp_text(b.string()) + " using 1:3:4 with filledcurves fc rgb '#f0c8b8' fs transparent solid 0.5 notitle, " +
          gp_text(b.string()) + " using 1:2 with linespoints lw 2 lc rgb '#9f3f1f' title 'LIRF+Verify, calibrated'\n";
    gp += "set output\n";
    return draw(name, gp);
  }

 private:
  std::string draw(const std::string& name, const std::string& script) {
    const fs::path gp = dir_ / (name + ".gp");
    write_text_file(gp, script);
    const pid_t pid = spawn_process(gnuplot_, {gp.string()}, dir_ / (name + ".log"));
    std::error_code ec;
    if (wait_process(pid) != 0) return "";
    fs::rename(dir_ / (name + ".png.partial"), dir_ / (name + ".png"), ec);
    if (ec) return "";
    fs::remove(dir_ / (name + ".log"), ec);
    return name + ".png";
  }

  fs::path dir_, gnuplot_;
};

// A stage's curves over seeds as a band: each seed's episode returns averaged in `bins` equal
// spans of the longest seed's steps, then mean ± std over the seeds, span by span.
inline std::string binned_band(const std::vector<std::vector<std::pair<double, long>>>& seeds, int bins = 40) {
  long span = 1;
  for (const auto& s : seeds)
    for (const auto& [ret, step] : s) span = std::max(span, step);
  std::vector<std::vector<std::pair<double, double>>> binned;
  for (const auto& s : seeds) {
    std::map<int, std::pair<double, int>> acc;  // bin -> (sum of returns, episodes)
    for (const auto& [ret, step] : s) {
      const int bin = std::min(bins - 1, static_cast<int>(static_cast<double>(step) / static_cast<double>(span) * bins));
      acc[bin].first += ret;
      ++acc[bin].second;
    }
    std::vector<std::pair<double, double>> series;
    for (const auto& [bin, sum] : acc)
      series.emplace_back((bin + 0.5) * static_cast<double>(span) / bins, sum.first / sum.second);
    binned.push_back(std::move(series));
  }
  return band_rows(binned);
}

// The "k = 1, 2, ..." series of a results.json list (success_by_budget).
inline std::vector<std::pair<double, double>> budget_series(const JsonValue& list) {
  std::vector<std::pair<double, double>> s;
  for (std::size_t k = 0; k < list.items().size(); ++k) s.emplace_back(k + 1.0, list.items()[k].number_or(NAN));
  return s;
}

// The option group's finished runs, each with its results.md and the replay pages it wrote
// (replays/*.html, experiment/replays.hpp), linked relative to where report.md goes.
inline std::string runs_index(const std::vector<RunRecord>& runs, const std::string& g, const fs::path& out) {
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(out), ec);
  auto link = [&](const fs::path& p) { return fs::weakly_canonical(fs::absolute(p), ec).lexically_relative(base).generic_string(); };
  std::string t;
  for (const RunRecord& r : runs) {
    if (r.options != g || !r.results) continue;
    std::vector<std::string> pages;
    if (fs::is_directory(r.dir / "replays", ec))
      for (const auto& f : fs::directory_iterator(r.dir / "replays"))
        if (f.path().extension() == ".html") pages.push_back(f.path().filename().string());
    std::sort(pages.begin(), pages.end());  // directory order is the file system's
    std::string cell;
    for (const std::string& p : pages) {
      if (!cell.empty()) cell += ' ';
      cell.append("[").append(fs::path(p).stem().string()).append("](").append(link(r.dir / "replays" / p)).append(")");
    }
    t += "| " + r.world + " | " + std::to_string(r.seed) + " | [results.md](" + link(r.dir / "results.md") + ") | " +
         (cell.empty() ? "-" : cell) + " |\n";
  }
  if (t.empty()) return "";
  return "### Runs and their replays\n\nEach finished run's own tables, and its replay pages (open one in any "
         "browser, offline).\n\n| world | seed | tables | replays |\n|---|---|---|---|\n" +
         t + "\n";
}

// The plots of one option group, per world, and their section of report.md.
inline std::string group_plots(const std::vector<RunRecord>& runs, const std::string& g, Plotter plot, int& drawn) {
  std::set<std::string> worlds;
  for (const RunRecord& r : runs)
    if (r.options == g && r.results) worlds.insert(r.world);
  std::string figures;
  for (const std::string& w : worlds) {
    std::vector<std::vector<std::pair<double, double>>> half, calibrated;
    std::map<int, std::vector<std::vector<std::pair<double, long>>>> curves;  // stage -> per seed
    for (const RunRecord& r : runs) {
      if (r.options != g || r.world != w || !r.results) continue;
      half.push_back(budget_series((*r.results)["verify"]["success_by_budget"]));
      calibrated.push_back(budget_series((*r.results)["verify_calibrated"]["success_by_budget"]));
      for (auto& [stage, rows] : read_curves(r.dir / "curves.csv")) curves[stage].push_back(std::move(rows));
    }
    std::vector<std::string> files{plot.budget(w + "_verify_budget", w + " (" + g + "): success against the verify budget",
                                               band_rows(half), band_rows(calibrated))};
    std::vector<std::pair<std::string, std::string>> stage_panels, irf_panel;
    for (const auto& [stage, seeds] : curves)
      (stage == 3 ? irf_panel : stage_panels)
          .emplace_back(stage_title(stage) + " (" + std::to_string(seeds.size()) + " seeds)", binned_band(seeds));
    if (!stage_panels.empty())
      files.push_back(plot.bands(w + "_curves", "training step", "episode return (the learner's reward)", stage_panels));
    if (!irf_panel.empty())
      files.push_back(plot.bands(w + "_irf_training", "training step", "IRF episode return (Eq. 1; 0 is certain and right)",
                                 irf_panel));
    figures += "#### " + w + "\n\n";
    for (const std::string& f : files)
      if (!f.empty()) {
        figures += "![" + f + "](" + (fs::path("plots") / g / f).string() + ")\n";
        ++drawn;
      }
    figures += "\n";
  }
  return "### Plots\n\nSuccess against the verify budget (Fig. 6), learning curves per stage, and the IRF's "
         "training return: curves.csv records each training episode's return, not a classification accuracy, so "
         "the IRF's accuracy is shown at the end of training only (Table 2) and its return (Eq. 1, the summed "
         "log-probability D gives the true label) during training. Bands are mean ± std over seeds.\n\n" +
         figures;
}
}  // namespace report_detail

// Writes report.md, report.csv and (gnuplot permitting) plots/; returns a line saying what it
// wrote.
inline std::string write_sweep_report(const ReportOptions& o) {
  using namespace report_detail;
  const fs::path out = o.out.empty() ? o.root : o.out;
  const std::vector<RunRecord> runs = read_runs(o.root);
  std::set<std::string> groups;
  for (const RunRecord& r : runs) groups.insert(r.options);
  std::optional<fs::path> gnuplot = o.plots ? find_on_path("gnuplot") : std::nullopt;

  std::size_t finished = 0;
  std::set<std::string> commits;  // the builds the runs came from, as results.json records them
  for (const RunRecord& r : runs)
    if (r.results) {
      ++finished;
      commits.insert((*r.results)["commit"].text());
    }
  std::string built;
  for (const std::string& c : commits) built += (built.empty() ? "`" : ", `") + c + "`";
  std::string md = "# Reproduction report\n\nGenerated by `reproduce --report " + o.root.string() + "` from " +
                   std::to_string(runs.size()) + " run directories (" + std::to_string(finished) +
                   " finished). Each figure is over seeds: mean ± sample standard deviation (n − 1), the "
                   "interquartile mean with its 95% stratified bootstrap percentile interval, and the "
                   "mean's interval (rliable's definitions, " +
                   std::to_string(o.replicates) +
                   " replicates); `seeds` counts the seeds that have the figure against the seeds "
                   "expected. The paper's figures are from Tables 1 and 2 and the appendix; a cell "
                   "with no finished run is marked **missing**.\n\n";
  if (!built.empty()) md += "The runs were built from commit " + built + ".\n\n";
  if (!o.plots) md += "Plots were not asked for (--no-plots).\n\n";
  else if (!gnuplot) md += "gnuplot was not found on PATH: no plots were drawn (install gnuplot-nox).\n\n";
  std::string csv = "table,options,world,method,paper_mean,paper_std,n,expected,mean,std,iqm,iqm_ci_low,iqm_ci_high,"
                    "mean_ci_low,mean_ci_high\n";

  const Builder b(runs, o.replicates);
  const std::vector<std::pair<std::string, std::string>> methods{
      {"vice", "VICE"},         {"lirf", "LIRF"},         {"lirf_verify", "LIRF+Verify"},
      {"gaifo", "GAIfO"},       {"manual_irf", "Manual IRF"}, {"gt_state", "GT State Reward"},
      {"lirf_verify_calibrated", "LIRF+Verify, calibrated threshold (not in the paper)"},
      {"lirf_verify_platt", "LIRF+Verify, D Platt-calibrated (not in the paper)"}};
  const std::vector<std::string> table1_worlds{"door_locking", "block_stacking", "valve_screwing"};
  int plots_drawn = 0;
  for (const std::string& g : groups) {
    md += "## Runs `" + g + "`\n\n### Table 1: task success\n\n";
    std::vector<Row> t1;
    for (const auto& [m, label] : methods)
      for (const std::string& w : table1_worlds) {
        if (m == "manual_irf" && w == "door_locking") continue;  // the paper has no such cell
        t1.push_back(b.row("table1", g, w, m, label, success_of));
      }
    std::vector<Row> agg;
    for (const auto& [m, label] : methods) agg.push_back(b.aggregate(t1, g, m, label));
    md += markdown_table(t1, "method") + "\nOver the worlds (IQM of every run, seeds resampled within each world):\n\n" +
          markdown_table(agg, "method");
    std::vector<Row> t2;
    for (const std::string& w : table1_worlds) t2.push_back(b.row("table2", g, w, "irf_accuracy", "IRF", irf_accuracy_of));
    md += "\n### Table 2: IRF task success classification accuracy\n\n" + markdown_table(t2, "classifier");
    std::vector<Row> tl;
    std::set<std::string> lambdas{"10", "100", "1000", "10000"};
    for (const RunRecord& r : runs)
      if (r.options == g && r.world == "door_locking" && r.results)
        for (const JsonValue& row : (*r.results)["lambda_ablation"].items())
          lambdas.insert(grid_detail::number_text(row["lambda"].number_or(NAN)));
    std::vector<std::string> sorted(lambdas.begin(), lambdas.end());
    std::sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& c) { return std::stod(a) < std::stod(c); });
    for (const std::string& l : sorted) tl.push_back(b.row("lambda", g, "door_locking", l, "λ = " + l, lambda_lirf_of));
    md += "\n### λ: door locking, LIRF success by Eq. 2's λ (`--ablate-lambda`)\n\n" + markdown_table(tl, "λ");
    std::vector<Row> tc;
    for (const auto& m : {"vice", "lirf"}) tc.push_back(b.row("door_closing", g, "door_closing", m, m == std::string("vice") ? "VICE" : "LIRF", success_of));
    md += "\n### Door closing (fully observed)\n\n" + markdown_table(tc, "method") + "\n";
    for (const auto* rows : {&t1, &agg, &t2, &tl, &tc}) csv += csv_rows(*rows);
    md += runs_index(runs, g, out);

    if (gnuplot) md += group_plots(runs, g, Plotter(out / "plots" / g, *gnuplot), plots_drawn);
  }
  if (groups.empty()) md += "No run directories were found.\n";
  write_text_file(out / "report.md", md);
  write_text_file(out / "report.csv", csv);
  return "report: " + (out / "report.md").string() + " and report.csv from " + std::to_string(finished) + " of " +
         std::to_string(runs.size()) + " runs" +
         (gnuplot ? ", " + std::to_string(plots_drawn) + " plots" : std::string(o.plots ? ", no gnuplot: no plots" : ""));
}

}  // namespace lirf
