#pragma once
// Running a sweep's cells. A cell runs as a child process: the world's own experiment program
// (door_locking, ...), found in `bin`, with --threads 1 and the cell's run directory as --out.
// Child processes rather than calls into the protocol because
//   - each program is the documented, tested way to make a run directory, with its own per-stage
//     resume: a killed cell continues from its last checkpoint, a finished one is left alone;
//   - cells are independent: a crash, a leak or an error in one cannot touch another, and any
//     backend (a local pool, an MPI rank, a SLURM array task) runs exactly the same command, so
//     the backends give byte-identical results by construction;
//   - `reproduce` itself needs no Bullet and compiles in seconds; the four programs are already
//     built, each with only its own world's templates.
// A child's stdout and stderr go to CELL/log.partial, renamed to CELL/log.txt when it ends, so a
// complete log is never half-written; the run's own files are written atomically by the program.
//
// cell_state() decides from the run directory alone whether a cell is finished: results.json
// and times.json present (times.json is written last), and results.json holding every method
// and ablation lambda the grid asks for. A finished run asked for a further baseline is resumed:
// its checkpoint already holds stages 1-4, so only the evaluation and baselines run again, and
// with every baseline and lambda it already has (with_existing_columns), so that no column a
// run directory holds is lost to a grid that did not ask for it.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/experiment/grid.hpp"
#include "lirf/io/json.hpp"
#include "lirf/io/process.hpp"
#include "lirf/io/text_file.hpp"

namespace lirf {

enum class CellState { fresh, partial, finished };

inline const char* cell_state_name(CellState s) {
  return s == CellState::finished ? "finished" : s == CellState::partial ? "partial" : "fresh";
}

namespace sweep_detail {
// A cell's results.json, or nothing if it has none or it cannot be read (the cell then runs
// again and the program resumes from its checkpoint).
inline std::optional<JsonValue> read_results(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::exists(dir / "results.json", ec)) return std::nullopt;
  try {
    return parse_json(read_text_file(dir / "results.json"), (dir / "results.json").string());
  } catch (const Error&) {
    return std::nullopt;
  }
}
}  // namespace sweep_detail

inline CellState cell_state(const SweepCell& c, const std::filesystem::path& root) {
  namespace fs = std::filesystem;
  const fs::path dir = root / c.dir;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return CellState::fresh;
  if (!fs::exists(dir / "times.json", ec)) return CellState::partial;
  const std::optional<JsonValue> j = sweep_detail::read_results(dir);
  if (!j) return CellState::partial;
  for (const std::string& m : c.methods)
    if (!(*j)["success"][m].is_number()) return CellState::partial;
  for (double l : c.ablate_lambdas) {
    bool found = false;
    for (const JsonValue& row : (*j)["lambda_ablation"].items()) found = found || row["lambda"].number_or(NAN) == l;
    if (!found) return CellState::partial;
  }
  return CellState::finished;
}

// `c` with the methods and ablation lambdas its run directory already holds added to its own.
inline SweepCell with_existing_columns(SweepCell c, const std::filesystem::path& root) {
  const std::optional<JsonValue> j = sweep_detail::read_results(root / c.dir);
  if (!j) return c;
  for (const SweepMethod& m : sweep_methods) {
    const std::string name(m.name);
    if ((*j)["success"][name].is_number() && std::find(c.methods.begin(), c.methods.end(), name) == c.methods.end())
      c.methods.push_back(name);
  }
  for (const JsonValue& row : (*j)["lambda_ablation"].items()) {
    const double l = row["lambda"].number_or(NAN);
    if (std::isfinite(l) && std::find(c.ablate_lambdas.begin(), c.ablate_lambdas.end(), l) == c.ablate_lambdas.end())
      c.ablate_lambdas.push_back(l);
  }
  return c;
}

// What became of a cell in this invocation.
struct CellOutcome {
  std::size_t index = 0;
  // busy: another sweep holds the cell (two sweeps on one root, an array task run twice).
  enum Kind { skipped = 0, ran = 1, failed = 2, busy = 3 } kind = skipped;
  int exit_code = 0;  // the child's exit status; 128 + N when killed by signal N
  double seconds = 0;
};

// CELL/.lock, held (flock) by the sweep that runs the cell; the kernel releases it when that
// process ends, however it ends, so a killed sweep leaves no stale lock. Not inherited by the
// child (O_CLOEXEC).
class CellLock {
 public:
  explicit CellLock(const std::filesystem::path& dir) {
    fd_ = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error("reproduce", "cannot open the cell's lock file", (dir / ".lock").string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~CellLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  CellLock(CellLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  CellLock(const CellLock&) = delete;
  CellLock& operator=(const CellLock&) = delete;
  CellLock& operator=(CellLock&& o) noexcept {
    if (this != &o) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

inline std::filesystem::path cell_program(const std::filesystem::path& bin, const std::string& world) {
  const std::filesystem::path p = bin / world;
  if (::access(p.c_str(), X_OK) != 0)
    throw Error("reproduce", "no experiment program for world " + world + " (build it, or give --bin DIR)", p.string());
  return p;
}


// Runs `cells` (a share of the grid's) with at most `jobs` children at a time, skipping the
// finished ones; `report(line)` is told of every start and end. Returns one outcome per cell, in
// the order given. Failures do not stop the others: the sweep runs what it can and says what
// failed.
template <class Report>
std::vector<CellOutcome> run_cells(const SweepGrid& g, const std::vector<SweepCell>& cells,
                                   const std::filesystem::path& root, const std::filesystem::path& bin, int jobs,
                                   Report&& report) {
  namespace fs = std::filesystem;
  require(jobs >= 1, "run_cells", "jobs must be at least 1", jobs);
  struct Running {
    pid_t pid;
    std::size_t slot;
    std::chrono::steady_clock::time_point start;
    CellLock lock;
  };
  std::vector<CellOutcome> outcomes(cells.size());
  std::vector<Running> running;
  std::size_t next = 0;
  auto finish = [&](const Running& r, int status) {
    const SweepCell& c = cells[r.slot];
    CellOutcome& o = outcomes[r.slot];
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
    o.exit_code = lirf::exit_code(status);
    o.kind = o.exit_code == 0 ? CellOutcome::ran : CellOutcome::failed;
    std::error_code ec;
    fs::rename(root / c.dir / "log.partial", root / c.dir / "log.txt", ec);
    char line[96];
    std::snprintf(line, sizeof line, "%s after %.0f s", o.exit_code == 0 ? "done" : "FAILED", o.seconds);
    report("cell " + std::to_string(c.index) + " " + c.dir.string() + ": " + line +
           (o.exit_code == 0 ? "" : " (exit " + std::to_string(o.exit_code) + "; see log.txt)"));
  };
  while (next < cells.size() || !running.empty()) {
    while (next < cells.size() && static_cast<int>(running.size()) < jobs) {
      const SweepCell& c = cells[next];
      outcomes[next].index = c.index;
      if (cell_state(c, root) == CellState::finished) {
        outcomes[next].kind = CellOutcome::skipped;
        ++next;
        continue;
      }
      const CellState before = cell_state(c, root);
      std::error_code ec;
      fs::create_directories(root / c.dir, ec);
      if (ec) throw Error("reproduce", "cannot create the cell directory " + (root / c.dir).string(), ec.message());
      CellLock lock(root / c.dir);
      if (!lock.held()) {
        outcomes[next].kind = CellOutcome::busy;
        report("cell " + std::to_string(c.index) + " " + c.dir.string() + ": busy, another sweep runs it; left alone");
        ++next;
        continue;
      }
      if (cell_state(c, root) == CellState::finished) {  // finished by another sweep meanwhile
        outcomes[next].kind = CellOutcome::skipped;
        ++next;
        continue;
      }
      const fs::path program = cell_program(bin, c.world);
      const pid_t pid = spawn_process(program, g.arguments(with_existing_columns(c, root), root),
                                      root / c.dir / "log.partial");
      running.push_back({pid, next, std::chrono::steady_clock::now(), std::move(lock)});
      report("cell " + std::to_string(c.index) + " " + c.dir.string() + ": started (" + cell_state_name(before) + ")");
      ++next;
    }
    // Poll our own children only: under mpirun the process may have others it must not reap.
    bool reaped = false;
    for (std::size_t i = 0; i < running.size();) {
      int status = 0;
      const pid_t r = ::waitpid(running[i].pid, &status, WNOHANG);
      if (r == running[i].pid) {
        finish(running[i], status);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
        reaped = true;
      } else {
        ++i;
      }
    }
    if (!reaped && !running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return outcomes;
}

// The cells of `all` that belong to share `rank` of `size` (round robin by index): an MPI rank's
// part of the grid.
inline std::vector<SweepCell> share_of(const std::vector<SweepCell>& all, int rank, int size) {
  require(size >= 1 && rank >= 0 && rank < size, "share_of", "rank must be in [0, size)", rank);
  std::vector<SweepCell> mine;
  for (const SweepCell& c : all)
    if (static_cast<int>(c.index % static_cast<std::size_t>(size)) == rank) mine.push_back(c);
  return mine;
}

// The summary every backend ends with, and sweep_times.json (wall-clock times, never in a run's
// results): outcomes of all cells, by index.
inline std::string sweep_summary(const std::vector<SweepCell>& cells, const std::vector<CellOutcome>& outcomes,
                                 double wall_seconds, int workers) {
  int ran = 0, skipped = 0, failed = 0, busy = 0;
  double cell_seconds = 0;
  for (const CellOutcome& o : outcomes) {
    ran += o.kind == CellOutcome::ran;
    skipped += o.kind == CellOutcome::skipped;
    failed += o.kind == CellOutcome::failed;
    busy += o.kind == CellOutcome::busy;
    cell_seconds += o.seconds;
  }
  // A SLURM task runs one cell of the grid: "1 of 20 cells".
  const std::string share =
      outcomes.size() == cells.size() ? "" : std::to_string(outcomes.size()) + " of ";
  std::string s = "sweep: " + share + std::to_string(cells.size()) + " cells, " + std::to_string(ran) + " run, " +
                  std::to_string(skipped) + " already finished, " + std::to_string(failed) + " failed";
  if (busy > 0) s += ", " + std::to_string(busy) + " busy in another sweep";
  char tail[160];
  std::snprintf(tail, sizeof tail, "; %.1f s wall on %d workers, %.1f cell-seconds", wall_seconds, workers,
                cell_seconds);
  s += tail;
  for (const CellOutcome& o : outcomes)
    if (o.kind == CellOutcome::failed)
      s += "\n  failed: cell " + std::to_string(o.index) + " " + cells[o.index].dir.string() + " (exit " +
           std::to_string(o.exit_code) + ")";
  return s;
}

inline std::string sweep_times_json(const std::vector<SweepCell>& cells, const std::vector<CellOutcome>& outcomes,
                                    double wall_seconds, int workers) {
  static constexpr const char* kinds[] = {"skipped", "ran", "failed", "busy"};
  char head[128];
  std::snprintf(head, sizeof head, "{\n  \"wall_seconds\": %.1f,\n  \"workers\": %d,\n  \"cells\": [", wall_seconds,
                workers);
  std::string j = head;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    char row[96];
    std::snprintf(row, sizeof row, "\", \"outcome\": \"%s\", \"exit\": %d, \"seconds\": %.1f}",
                  kinds[outcomes[i].kind], outcomes[i].exit_code, outcomes[i].seconds);
    j += std::string(i ? "," : "") + "\n    {\"cell\": " + std::to_string(outcomes[i].index) + ", \"dir\": \"" +
         cells[outcomes[i].index].dir.string() + row;
  }
  return j + "\n  ]\n}\n";
}

}  // namespace lirf
