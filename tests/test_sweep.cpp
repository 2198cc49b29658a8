// The sweep's grid (lirf/experiment/grid.hpp), its reading of run directories (sweep.hpp,
// io/json.hpp) and the report (report.hpp), on hand-made run directories: no experiment runs
// here. The sweep itself, its backends and kill-and-resume are tested on the real programs
// (examples/reproduce_tests.cmake).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "lirf/experiment/grid.hpp"
#include "lirf/experiment/report.hpp"
#include "lirf/experiment/results.hpp"
#include "lirf/experiment/sweep.hpp"
#include "lirf/io/json.hpp"
#include "lirf/io/text_file.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {
// The lirf::Error a grid text raises, as its message ("" if none).
std::string grid_error(const std::string& key, const std::string& value) {
  lirf::SweepGrid g;
  try {
    lirf::set_grid_key(g, key, value);
  } catch (const lirf::Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A finished run directory with these successes, as the programs write it.
void fake_run(const fs::path& dir, const std::string& world, std::uint64_t seed, double vice, double lirf,
              double accuracy) {
  lirf::ExperimentResults r;
  r.name = world;
  r.seed = seed;
  r.vice = vice;
  r.lirf = lirf;
  r.verify.success_rate = lirf + 0.1;
  r.verify.success_by_budget = {lirf, lirf + 0.05, lirf + 0.1};
  r.verify_calibrated.success_rate = lirf;
  r.irf.accuracy = accuracy;
  r.lambda_ablation.push_back({100, lirf / 2, lirf});
  lirf::write_text_file(dir / "results.json", lirf::results_json(r));
  lirf::write_text_file(dir / "times.json", "{\"train_seconds\": 1.0, \"total_seconds\": 2.0}\n");
  lirf::write_text_file(dir / "curves.csv", "stage,episode,step,return\n1,0,10,-1.5\n1,1,20,-1\n3,0,5,-0.7\n4,0,30,2\n");
}
}  // namespace

TEST_CASE("sweep grid: an unknown world or method is an error naming it") {
  CHECK(contains(grid_error("worlds", "door_locking,door_lockng"), "unknown world"));
  CHECK(contains(grid_error("worlds", "door_locking,door_lockng"), "(got door_lockng)"));
  CHECK(contains(grid_error("methods", "lirf,gaifoo"), "unknown method"));
  CHECK(contains(grid_error("methods", "lirf,gaifoo"), "(got gaifoo)"));
  CHECK(contains(grid_error("worlds", "door_locking,door_locking"), "given twice"));
  CHECK(contains(grid_error("speed", "3"), "unknown key"));
  CHECK(grid_error("worlds", "all").empty());
  CHECK(grid_error("methods", "vice,lirf,lirf_verify,gaifo,manual_irf,gt_state").empty());
}

TEST_CASE("sweep grid: a bad seed list is an error naming the item") {
  CHECK(contains(grid_error("seeds", "1-x"), "(got 1-x)"));
  CHECK(contains(grid_error("seeds", "5-1"), "must ascend (got 5-1)"));
  CHECK(contains(grid_error("seeds", "1-3,2"), "seed 2 is given twice"));
  CHECK(contains(grid_error("seeds", "1,,2"), "empty item"));
  CHECK(contains(grid_error("seeds", "-3"), "(got -3)"));
  CHECK(contains(grid_error("scale", "0.5,abc"), "(got abc)"));
  CHECK(contains(grid_error("scale", "0"), "must be in [1e-06, 100] (got 0)"));
  CHECK(contains(grid_error("episodes", "0"), "episodes must be in"));
  CHECK(lirf::parse_seed_list("1-3,10") == std::vector<std::uint64_t>{1, 2, 3, 10});
  CHECK(lirf::parse_seed_list("0") == std::vector<std::uint64_t>{0});
}

TEST_CASE("sweep grid: a grid file names the line of a bad item and reads back what grid_text wrote") {
  lirf::SweepGrid g;
  try {
    lirf::read_grid_text(g, "# a grid\nworlds = valve_screwing\n\nmethods = lirf, bogus\n", "my.grid");
    FAIL("no error");
  } catch (const lirf::Error& e) {
    CHECK(e.where() == "my.grid:4");
    CHECK(contains(e.what(), "unknown method"));
    CHECK(e.value() == "bogus");
  }
  CHECK_THROWS_WITH_AS(lirf::read_grid_text(g, "worlds door_locking\n", "f"), doctest::Contains("f:1"), lirf::Error);

  lirf::SweepGrid a;
  lirf::read_grid_text(a, "worlds = door_locking, valve_screwing\nseeds = 1-2\nscale = 0.5,0.002\nmethods = lirf,gaifo\n"
                          "ablate-lambda = 10,100\nepisodes = 4\n", "a");
  lirf::SweepGrid b;
  lirf::read_grid_text(b, lirf::grid_text(a), "b");
  CHECK(lirf::grid_text(a) == lirf::grid_text(b));
  CHECK(b.seeds == a.seeds);
  CHECK(b.scales == a.scales);
}

TEST_CASE("sweep grid: cells are world, scale, lambda, seed in order, each with its directory and flags") {
  lirf::SweepGrid g;
  lirf::set_grid_key(g, "worlds", "door_locking,valve_screwing");
  lirf::set_grid_key(g, "seeds", "1-2");
  lirf::set_grid_key(g, "scale", "0.5,1");
  lirf::set_grid_key(g, "methods", "vice,lirf,gaifo");
  lirf::set_grid_key(g, "episodes", "10");
  const auto cells = g.cells();
  REQUIRE(cells.size() == 8);
  CHECK(cells[0].dir == fs::path("door_locking/scale-0.5_episodes-10/seed-0001"));
  CHECK(cells[1].dir == fs::path("door_locking/scale-0.5_episodes-10/seed-0002"));
  CHECK(cells[2].dir == fs::path("door_locking/scale-1_episodes-10/seed-0001"));
  CHECK(cells[7].dir == fs::path("valve_screwing/scale-1_episodes-10/seed-0002"));
  CHECK(cells[7].index == 7);
  const auto args = g.arguments(cells[3], "runs");
  const std::vector<std::string> expected{"--out", "runs/door_locking/scale-1_episodes-10/seed-0002", "--seed", "2",
                                          "--scale", "1", "--threads", "1", "--episodes", "10", "--gaifo"};
  CHECK(args == expected);
  CHECK(g.estimated_seconds(cells[2]) > g.estimated_seconds(cells[0]));
  // Shares for two MPI ranks: every cell once.
  const auto r0 = lirf::share_of(cells, 0, 2), r1 = lirf::share_of(cells, 1, 2);
  CHECK(r0.size() + r1.size() == cells.size());
  CHECK(r1[0].index == 1);
  lirf::SweepGrid none;
  CHECK_THROWS_AS(none.cells(), lirf::Error);
}

TEST_CASE("sweep grid: a variant is an axis of --set settings, with its own directory, and bad ones are named") {
  lirf::SweepGrid g;
  lirf::read_grid_text(g,
                       "worlds = door_locking\nseeds = 1-2\nvariant = default\n"
                       "variant = lirf_task.train_freq=2 lirf_steps=1600000\n",
                       "g");
  const auto cells = g.cells();
  REQUIRE(cells.size() == 4);
  CHECK(cells[1].dir == fs::path("door_locking/scale-1/seed-0002"));
  CHECK(cells[2].dir == fs::path("door_locking/scale-1_set-lirf_task.train_freq=2+lirf_steps=1600000/seed-0001"));
  const auto args = g.arguments(cells[3], "runs");
  const std::vector<std::string> expected{
      "--out",   "runs/door_locking/scale-1_set-lirf_task.train_freq=2+lirf_steps=1600000/seed-0002",
      "--seed",  "2",
      "--scale", "1",
      "--threads", "1",
      "--episodes", "100",
      "--set",   "lirf_task.train_freq=2",
      "--set",   "lirf_steps=1600000"};
  CHECK(args == expected);
  lirf::SweepGrid back;
  lirf::read_grid_text(back, lirf::grid_text(g), "back");
  CHECK(lirf::grid_text(back) == lirf::grid_text(g));
  CHECK(back.variants == g.variants);

  CHECK(contains(grid_error("variant", "lirf_steps"), "every item is KEY=VALUE (a --set of the program), or default (got lirf_steps)"));
  CHECK(contains(grid_error("variant", "lirf_steps=1e+06"), "a value holds only"));
  CHECK(contains(grid_error("variant", "Task.x=1"), "a key holds only"));
  CHECK(contains(grid_error("variant", "a=1 a=2"), "a key given twice (got a=2)"));
  CHECK(contains(grid_error("variant", "default a=1"), "default holds no settings"));
  CHECK(contains(grid_error("variant", "  "), "no settings"));
  lirf::SweepGrid twice;
  lirf::set_grid_key(twice, "variant", "a=1");
  CHECK_THROWS_WITH_AS(lirf::set_grid_key(twice, "variant", "a=1"), doctest::Contains("given twice"), lirf::Error);
}

TEST_CASE("sweep: a cell is finished only when results.json holds every method asked for") {
  TempDir tmp("sweep_state");
  lirf::SweepGrid g;
  lirf::set_grid_key(g, "worlds", "door_locking");
  auto cell = [&] { return g.cells().at(0); };
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::fresh);
  fs::create_directories(tmp.path / cell().dir);
  lirf::write_text_file(tmp.path / cell().dir / "door_locking.ckpt", "x");
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::partial);
  fake_run(tmp.path / cell().dir, "door_locking", 1, 0.1, 0.6, 0.9);
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::finished);
  lirf::set_grid_key(g, "methods", "lirf,gaifo");  // GAIfO was not run: resume to add it
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::partial);
  lirf::set_grid_key(g, "methods", "lirf");
  lirf::set_grid_key(g, "ablate-lambda", "100");
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::finished);
  lirf::set_grid_key(g, "ablate-lambda", "100,1000");
  CHECK(lirf::cell_state(cell(), tmp.path) == lirf::CellState::partial);
  // Resumed, the cell keeps what its directory already has: lambda 100 and the success figures
  // results.json holds (fake_run wrote no baseline, so none is added).
  const lirf::SweepCell resumed = lirf::with_existing_columns(cell(), tmp.path);
  CHECK(resumed.ablate_lambdas == std::vector<double>{100, 1000});
  CHECK(std::find(resumed.methods.begin(), resumed.methods.end(), "lirf_verify_calibrated") != resumed.methods.end());
  CHECK(std::find(resumed.methods.begin(), resumed.methods.end(), "gaifo") == resumed.methods.end());
}

TEST_CASE("sweep: a cell another sweep holds is left alone") {
  TempDir tmp("sweep_lock");
  lirf::SweepGrid g;
  lirf::set_grid_key(g, "worlds", "block_stacking");
  const auto cells = g.cells();
  fs::create_directories(tmp.path / cells[0].dir);
  {
    const lirf::CellLock first(tmp.path / cells[0].dir);
    REQUIRE(first.held());
    CHECK_FALSE(lirf::CellLock(tmp.path / cells[0].dir).held());
    // The sweep does not start the cell: no program is even looked for (the path is bogus).
    std::vector<std::string> said;
    const auto out = lirf::run_cells(g, cells, tmp.path, tmp.path / "no-such-bin", 1,
                                     [&](const std::string& line) { said.push_back(line); });
    REQUIRE(out.size() == 1);
    CHECK(out[0].kind == lirf::CellOutcome::busy);
    REQUIRE(said.size() == 1);
    CHECK(contains(said[0], "busy, another sweep runs it"));
  }
  CHECK(lirf::CellLock(tmp.path / cells[0].dir).held());  // released with its holder
}

TEST_CASE("sweep grid: a [world] section sets that world's methods and ablation") {
  lirf::SweepGrid g;
  lirf::read_grid_text(g, "worlds = door_locking, door_closing\nmethods = vice,lirf,gaifo\n"
                          "[door_locking]\nablate-lambda = 10,100\n[door_closing]\nmethods = vice,lirf\n", "paper.grid");
  const auto cells = g.cells();
  REQUIRE(cells.size() == 2);
  CHECK(cells[0].methods == std::vector<std::string>{"vice", "lirf", "gaifo"});
  CHECK(cells[0].ablate_lambdas == std::vector<double>{10, 100});
  CHECK(cells[1].methods == std::vector<std::string>{"vice", "lirf"});
  CHECK(cells[1].ablate_lambdas.empty());
  const auto args = g.arguments(cells[0], "r");
  CHECK(std::find(args.begin(), args.end(), "10,100") != args.end());
  lirf::SweepGrid back;
  lirf::read_grid_text(back, lirf::grid_text(g), "back");
  CHECK(lirf::grid_text(back) == lirf::grid_text(g));
  CHECK_THROWS_WITH_AS(lirf::read_grid_text(back, "[door_lock]\n", "f"), doctest::Contains("f:1: a section for an unknown world (got door_lock)"),
                       lirf::Error);
  CHECK_THROWS_WITH_AS(lirf::read_grid_text(back, "[door_closing]\nseeds = 1\n", "f"), doctest::Contains("f:2"), lirf::Error);
  lirf::SweepGrid stray;
  lirf::read_grid_text(stray, "worlds = door_locking\n[valve_screwing]\nmethods = lirf\n", "f");
  CHECK_THROWS_WITH_AS(stray.cells(), doctest::Contains("not in worlds (got valve_screwing)"), lirf::Error);
}

TEST_CASE("sweep json: results.json reads back, and malformed text is an error with its offset") {
  lirf::ExperimentResults r;
  r.name = "door_locking";
  r.vice = 0.25;
  r.lirf = 0.640625;
  const auto j = lirf::parse_json(lirf::results_json(r), "results.json");
  CHECK(j["schema"].text() == "lirf-experiment-1");
  CHECK(j["success"]["lirf"].number_or(-1) == 0.640625);
  CHECK(j["success"]["gaifo"].is_null());
  CHECK(j["no"]["such"]["member"].is_null());
  CHECK(j["lirf_training"]["reperformed"].number_or(-1) == 0);
  CHECK(lirf::results_markdown(r).find("re-performs") == std::string::npos);  // the row only when there were some
  r.task_reward.episodes = 40;
  r.task_reward.retried = 7;
  const auto k = lirf::parse_json(lirf::results_json(r), "results.json");
  CHECK(k["lirf_training"]["episodes"].number_or(-1) == 40);
  CHECK(k["lirf_training"]["reperformed"].number_or(-1) == 7);
  CHECK(contains(lirf::results_markdown(r), "| Stage 4, Verify-aware training | 40 episodes, 7 of them re-performs"));
  CHECK(lirf::parse_json("[1, \"a\\u0041\", true, null]", "x").items().size() == 4);
  CHECK_THROWS_WITH_AS(lirf::parse_json("{\"a\": 1,}", "bad.json"), doctest::Contains("bad.json: not valid JSON"),
                       lirf::Error);
  CHECK_THROWS_WITH_AS(lirf::parse_json("{\"a\": 1} x", "bad.json"), doctest::Contains("at byte 9"), lirf::Error);
}

TEST_CASE("sweep report: tables from run directories alone, the paper beside them, missing cells marked") {
  TempDir tmp("sweep_report");
  lirf::SweepGrid g;
  lirf::set_grid_key(g, "worlds", "door_locking,block_stacking");
  lirf::set_grid_key(g, "seeds", "1-3");
  lirf::write_text_file(tmp.path / "grid.txt", lirf::grid_text(g));
  fake_run(tmp.path / "door_locking/scale-1/seed-0001", "door_locking", 1, 0.0, 0.5, 0.9);
  fake_run(tmp.path / "door_locking/scale-1/seed-0002", "door_locking", 2, 0.1, 0.7, 1.0);
  lirf::write_text_file(tmp.path / "door_locking/scale-1/seed-0002/replays/lirf_success.html", "<html></html>\n");
  lirf::write_text_file(tmp.path / "door_locking/scale-1/seed-0002/replays/lirf_failure.html", "<html></html>\n");
  lirf::ReportOptions o;
  o.root = tmp.path;
  o.plots = false;
  o.replicates = 2000;
  const std::string line = lirf::write_sweep_report(o);
  CHECK(contains(line, "from 2 of 6 runs"));
  const std::string md = lirf::read_text_file(tmp.path / "report.md");
  const std::string csv = lirf::read_text_file(tmp.path / "report.csv");
  // Door locking, LIRF: seeds 0.5 and 0.7 of 3 expected; mean 0.6, sample std sqrt(0.02).
  CHECK(contains(md, "| door_locking | LIRF | 0.640 ± 0.053 | 0.600 ± 0.141 |"));
  CHECK(contains(md, "2/3 (incomplete)"));
  CHECK(contains(md, "| block_stacking | LIRF | 0.846 ± 0.027 | **missing** | | | 0/3 |"));
  CHECK(contains(md, "| valve_screwing | LIRF | 0.820 | **missing** (no run asked for it) | | | 0/0 |"));
  // GAIfO was not in the grid: marked, and not counted as expected.
  CHECK(contains(md, "| door_locking | GAIfO | 0.112 ± 0.024 | **missing** (no run asked for it) | | | 0/0 |"));
  CHECK(contains(md, "| door_locking | λ = 100 | 0.540 | 0.300 ± 0.071 |"));
  CHECK(contains(md, "| door_locking | IRF | 0.992 ± 0.006 | 0.950 ± 0.071 |"));
  CHECK(contains(md, "Plots were not asked for"));
  CHECK(contains(csv, "table1,scale-1,door_locking,lirf,0.64,0.053,2,3,0.6,"));
  CHECK(contains(csv, "table1,scale-1,block_stacking,lirf,0.846,0.027,0,3,,"));
  // Each finished run is listed with its tables and replay pages, linked relative to report.md.
  CHECK(contains(md, "| door_locking | 1 | [results.md](door_locking/scale-1/seed-0001/results.md) | - |"));
  CHECK(contains(md, "| door_locking | 2 | [results.md](door_locking/scale-1/seed-0002/results.md) | "
                     "[lirf_failure](door_locking/scale-1/seed-0002/replays/lirf_failure.html) "
                     "[lirf_success](door_locking/scale-1/seed-0002/replays/lirf_success.html) |"));
  // The same directories give the same bytes.
  const std::string again = (lirf::write_sweep_report(o), lirf::read_text_file(tmp.path / "report.md"));
  CHECK(again == md);
}
