// reproduce: the paper's experiments as one sweep, and the report on them.
//
//   reproduce --worlds door_locking,block_stacking,valve_screwing --seeds 1-5 --out runs
//             --methods vice,lirf,lirf_verify,gaifo,manual_irf,gt_state   # Table 1, on all cores
//   reproduce --grid grid.txt --dry-run         # the cells, their state and estimated cost
//   reproduce --report runs                     # runs/report.md, report.csv, plots/
//
// A cell is one run of a world's experiment program (door_locking, ...; found next to this
// program or in --bin) in its own directory runs/<world>/<options>/seed-NNNN; methods are the
// columns every cell fills (lirf/experiment/grid.hpp says why). Finished cells are skipped, an
// interrupted one resumes from its last checkpointed stage, so a killed sweep is continued by
// running the same command again. Backends, all running the same child command per cell:
//   - local: --jobs N worker processes (default: the number of cores), --threads 1 each;
//   - MPI (reproduce_mpi, built when CMake finds MPI): under mpirun, rank r runs the cells whose
//     index is r modulo the number of ranks, and rank 0 gathers and prints the summary;
//   - a scheduler's array job: --cell slurm runs the one cell SLURM_ARRAY_TASK_ID names.
// docs/reproduce.md has the details, a SLURM job script and the cluster recipe.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "lirf/experiment/grid.hpp"
#include "lirf/experiment/report.hpp"
#include "lirf/experiment/sweep.hpp"
#include "lirf/io/cli.hpp"
#include "lirf/io/text_file.hpp"

#ifdef LIRF_REPRODUCE_MPI
#include <mpi.h>
#endif

namespace fs = std::filesystem;

namespace {

// Where this process runs: its rank and the number of ranks (1 without MPI).
struct World {
  int rank = 0, size = 1;
};

// The outcomes of every rank's share, on rank 0 (elsewhere: the rank's own). Each outcome
// travels as four doubles: index, kind, exit code, seconds.
std::vector<lirf::CellOutcome> gather(const World& w, const std::vector<lirf::CellOutcome>& mine) {
#ifdef LIRF_REPRODUCE_MPI
  if (w.size > 1) {
    std::vector<double> packed;
    for (const auto& o : mine)
      packed.insert(packed.end(), {static_cast<double>(o.index), static_cast<double>(o.kind),
                                   static_cast<double>(o.exit_code), o.seconds});
    const int count = static_cast<int>(packed.size());
    std::vector<int> counts(static_cast<std::size_t>(w.size)), offsets(static_cast<std::size_t>(w.size));
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < w.size; ++r) offsets[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
    std::vector<double> all(static_cast<std::size_t>(w.rank == 0 ? total : 0));
    MPI_Gatherv(packed.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                MPI_COMM_WORLD);
    std::vector<lirf::CellOutcome> out;
    for (std::size_t i = 0; i + 3 < all.size(); i += 4) {
      lirf::CellOutcome o;
      o.index = static_cast<std::size_t>(all[i]);
      o.kind = static_cast<lirf::CellOutcome::Kind>(static_cast<int>(all[i + 1]));
      o.exit_code = static_cast<int>(all[i + 2]);
      o.seconds = all[i + 3];
      out.push_back(o);
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
    return w.rank == 0 ? out : mine;
  }
#else
  (void)w;
#endif
  return mine;
}

std::string hours(double seconds) {
  char b[64];
  std::snprintf(b, sizeof b, "%.0f s (%.2f h)", seconds, seconds / 3600);
  return b;
}

// The estimated wall time of the cells not finished on `workers` workers: whole cells per
// worker, so never shorter than the longest cell. `rescale` multiplies every cell's budget.
double estimated_wall(const lirf::SweepGrid& g, const std::vector<lirf::SweepCell>& cells, const fs::path& root,
                      int workers, double rescale = 1) {
  double total = 0, longest = 0;
  for (lirf::SweepCell c : cells) {
    if (lirf::cell_state(c, root) == lirf::CellState::finished) continue;
    c.scale *= rescale;
    const double cost = g.estimated_seconds(c);
    total += cost;
    longest = std::max(longest, cost);
  }
  return std::max(total / workers, longest);
}

// --dry-run: every cell with its state and estimated cost, then the totals per backend size,
// and with --fit-hours the budget scale at which the grid would fit in that time.
void dry_run(const lirf::SweepGrid& g, const std::vector<lirf::SweepCell>& cells, const fs::path& root, int workers,
             double fit_hours) {
  double remaining = 0;
  int left = 0;
  for (const auto& c : cells) {
    const lirf::CellState s = lirf::cell_state(c, root);
    const double cost = s == lirf::CellState::finished ? 0 : g.estimated_seconds(c);
    remaining += cost;
    left += s != lirf::CellState::finished;
    std::printf("%4zu  %-48s %-8s %8.0f s\n", c.index, c.dir.c_str(), lirf::cell_state_name(s), cost);
  }
  std::printf("\n%zu cells, %d to run; estimated %s of one-thread cell time\n", cells.size(), left,
              hours(remaining).c_str());
  std::vector<int> sizes{1, 2, workers, 64};
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  for (int n : sizes) std::printf("  on %3d workers: about %s wall\n", n, hours(estimated_wall(g, cells, root, n)).c_str());
  if (fit_hours > 0) {
    // The estimate grows with the scale: bisect for the largest multiplier that fits.
    double lo = 0, hi = 1;
    while (hi < 1e3 && estimated_wall(g, cells, root, workers, hi) <= fit_hours * 3600) hi *= 2;
    for (int i = 0; i < 50; ++i) {
      const double mid = (lo + hi) / 2;
      (estimated_wall(g, cells, root, workers, mid) <= fit_hours * 3600 ? lo : hi) = mid;
    }
    std::printf("  to fit %.2f h on %d workers: every scale times %.3f (%s)\n", fit_hours, workers, lo,
                lo > 0 ? "the budgets the estimate allows" : "not even the evaluation fits");
  }
  std::printf("(estimates from docs/results' timings of the 2-core development machine, one thread per cell)\n");
}

// `gathered` is set once every rank has passed the gather: an error after it needs no abort.
int reproduce(int argc, char** argv, const World& world, bool& gathered) {
  std::string grid_file, worlds, methods, seeds, scale, lambda, ablate, episodes, cell, report;
  std::string out = "runs", bin;
  std::vector<std::string> variants;
  bool dry = false, no_plots = false;
  double fit_hours = 0;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int jobs = world.size > 1 ? 1 : cores;
  lirf::CommandLine cli("reproduce", "the paper's experiments as a resumable sweep, and the report on them");
  cli.option("--grid", grid_file, "a grid file of key = value lines (the keys below, without --)");
  cli.option("--worlds", worlds, "door_locking,door_closing,valve_screwing,block_stacking or all");
  cli.option("--methods", methods,
             "vice,lirf,lirf_verify,lirf_verify_calibrated,lirf_verify_platt (every run), gaifo,manual_irf,gt_state (baselines)");
  cli.option("--seeds", seeds, "seeds, e.g. 1-5 or 1,3,7 (default 1)");
  cli.option("--scale", scale, "budget scales, an axis, e.g. 0.25,1 (default 1)");
  cli.option("--lambda", lambda, "Eq. 2's lambdas, an axis (default: the task's)");
  cli.option("--ablate-lambda", ablate, "the lambda table: --ablate-lambda in every cell, e.g. 10,100,1000,10000");
  cli.repeated("--variant", "TEXT", variants,
               "an axis of settings: 'KEY=VALUE KEY=VALUE' passed to each cell as --set (or default); "
               "replaces the grid file's variants");
  cli.option("--episodes", episodes, "evaluation episodes per method (default 100)");
  cli.option("--out", out, "the sweep's root: one run directory per cell");
  cli.option("--jobs", jobs, "cells run at a time by this process (default: the cores; 1 per MPI rank)",
             lirf::within(1, 4096));
  cli.flag("--dry-run", dry, "list the cells, their state and estimated cost; run nothing");
  cli.option("--fit-hours", fit_hours, "with --dry-run: the budget scale at which the grid fits in H hours",
             lirf::within(0.0, 1e4));
  cli.option("--cell", cell, "run only this cell index, or `slurm`: the one SLURM_ARRAY_TASK_ID names");
  cli.option("--bin", bin, "where the experiment programs are (default: next to reproduce)");
  cli.option("--report", report, "write DIR/report.md, report.csv and plots from DIR's run directories; run nothing");
  cli.flag("--no-plots", no_plots, "with --report: no gnuplot");
  if (!cli.parse(argc, argv)) return gathered = true, 0;

  if (!report.empty()) {
    lirf::ReportOptions o;
    o.root = report;
    o.plots = !no_plots;
    gathered = true;  // no collective follows
    if (world.rank == 0) std::printf("%s\n", lirf::write_sweep_report(o).c_str());
    return 0;
  }

  lirf::SweepGrid g;
  if (!grid_file.empty()) lirf::read_grid_text(g, lirf::read_text_file(grid_file), grid_file);
  for (const auto& [key, value] : {std::pair{"worlds", &worlds}, {"methods", &methods}, {"seeds", &seeds},
                                   {"scale", &scale}, {"lambda", &lambda}, {"ablate-lambda", &ablate},
                                   {"episodes", &episodes}})
    if (!value->empty()) lirf::set_grid_key(g, key, *value);
  if (!variants.empty()) g.variants.clear();
  for (const std::string& v : variants) lirf::set_grid_key(g, "variant", v);
  const std::vector<lirf::SweepCell> cells = g.cells();
  const fs::path root = out;
  if (dry) {
    gathered = true;
    if (world.rank == 0) dry_run(g, cells, root, jobs * world.size, fit_hours);
    return 0;
  }

  const fs::path programs = bin.empty() ? fs::read_symlink("/proc/self/exe").parent_path() : fs::path(bin);
  for (const std::string& w : g.worlds) lirf::cell_program(programs, w);  // all there before anything starts
  std::vector<lirf::SweepCell> mine;
  if (!cell.empty()) {
    if (world.size > 1) throw lirf::Error("reproduce", "--cell runs one cell in one process; under mpirun the ranks share the grid", cell);
    std::string index = cell;
    if (cell == "slurm") {
      const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
      if (id == nullptr) throw lirf::Error("reproduce", "--cell slurm needs SLURM_ARRAY_TASK_ID (an array job)", "");
      index = id;
    }
    const auto i = lirf::parse_number<std::size_t>(index, "reproduce", "--cell");
    if (i >= cells.size())
      throw lirf::Error("reproduce", "--cell must be below the grid's " + std::to_string(cells.size()) + " cells", index);
    mine.push_back(cells[i]);
  } else {
    mine = lirf::share_of(cells, world.rank, world.size);
  }
  if (world.rank == 0) lirf::write_text_file(root / "grid.txt", lirf::grid_text(g));

  const auto t0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& line) {
    std::printf("%s%s\n", world.size > 1 ? ("[rank " + std::to_string(world.rank) + "] ").c_str() : "", line.c_str());
    std::fflush(stdout);
  };
  const auto outcomes = gather(world, lirf::run_cells(g, mine, root, programs, jobs, say));
  gathered = true;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool failed = false;
  for (const auto& o : outcomes) failed = failed || o.kind == lirf::CellOutcome::failed;
  if (world.rank == 0) {
    std::printf("%s\n", lirf::sweep_summary(cells, outcomes, wall, jobs * world.size).c_str());
    // One file per selection, so that array tasks do not overwrite each other's times.
    const std::string name = cell.empty() ? "sweep_times.json" : "sweep_times_cell_" + std::to_string(mine[0].index) + ".json";
    lirf::write_text_file(root / name, lirf::sweep_times_json(cells, outcomes, wall, jobs * world.size));
  }
  return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  World world;
  bool gathered = false;
#ifdef LIRF_REPRODUCE_MPI
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &world.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world.size);
#endif
  const int rc = lirf::run_program("reproduce", [&] { return reproduce(argc, argv, world, gathered); });
#ifdef LIRF_REPRODUCE_MPI
  // A rank that failed before the summary would leave the others waiting in the gather.
  if (rc != 0 && world.size > 1 && !gathered) MPI_Abort(MPI_COMM_WORLD, rc);
  MPI_Finalize();
#endif
  return rc;
}
