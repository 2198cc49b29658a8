// worlds_tour: a look at the three bundled Bullet worlds. For each world, the scripted probe
// (the paper's "Manual IRF") is run on a positive and a negative example that look alike, and
// the scripted expert solves the task from a reset. Every run is written as CSV; where gnuplot
// is installed, one PNG per world shows the variable the probe reveals (door opening, tower
// height, valve turn) for both examples: the paper's Figure 5 as a plot. Each probe run on an
// example is also a replay page (lirf/viz/replay_html.hpp): DIR/replays/WORLD_positive.html and
// WORLD_negative.html, self-contained, to open in any browser.
// Ground-truth accessors are used freely here: this is evaluation, not learning.
//   worlds_tour [--out DIR] [--seed N]   (--help lists them)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "lirf/envs/bullet/blocks.hpp"
#include "lirf/envs/bullet/door.hpp"
#include "lirf/envs/bullet/valve.hpp"
#include "lirf/io/cli.hpp"
#include "lirf/io/csv.hpp"
#include "lirf/viz/recording.hpp"
#include "lirf/viz/replay_html.hpp"

namespace fs = std::filesystem;
using lirf::Rng;
using namespace lirf::envs;

namespace {

constexpr double deg = 180 / std::numbers::pi;

// Rounds to 1/`per_unit` so that CSV columns read 0.3 rather than 0.30000000000000004
// (dividing by the exact integer gives the double nearest to the decimal).
double tidy(double x, double per_unit = 1e6) { return std::round(x * per_unit) / per_unit; }

template <class V>
double max_abs_difference(const V& a, const V& b) {
  return double((a - b).cwiseAbs().maxCoeff());
}

// One curve of a figure: column `y` against column `x` of a CSV file.
struct Curve {
  fs::path csv;
  std::string x, y, title;
};
struct Figure {
  std::string name, title, xlabel, ylabel, style;
  std::vector<Curve> curves;
  std::string settings = "set key top left";  // gnuplot lines for this figure only
};

// ---- replay pages ----------------------------------------------------------------------------

// Runs `probe_run()` on world `w` with a recorder attached and writes the recording as the page
// DIR/replays/STEM_positive.html or _negative.html. No classifier here, so no D curve; the
// example's ground truth is what it was built to be.
template <class World, class ProbeRun>
auto recorded(const fs::path& out, const std::string& stem, bool positive, const std::string& what,
              World& w, ProbeRun probe_run) {
  lirf::viz::Recorder recorder;
  w.attach(&recorder);
  const auto run = probe_run();
  w.attach(nullptr);
  lirf::ReplayAnnotations a;
  a.title = recorder.recording().world + ": the scripted probe on a " + (positive ? "positive" : "negative") +
            " example";
  a.description = what;
  a.ground_truth = positive;
  const fs::path page = out / "replays" / (stem + (positive ? "_positive.html" : "_negative.html"));
  lirf::write_replay_html(page, recorder.recording(), a);
  std::printf("  replay %s\n", page.string().c_str());
  return run;
}

// ---- door ------------------------------------------------------------------------------------

const char* grasp_name(DoorGrasp g) {
  return g == DoorGrasp::knob ? "knob" : g == DoorGrasp::handle ? "handle" : "nothing";
}

std::vector<std::string> door_columns() {
  return {"step", "time_s", "door_angle_deg", "latch_angle_deg", "hand_x", "hand_y", "hand_z",
          "grasp", "locked"};
}
template <class D>
void door_row(lirf::CsvWriter& csv, const D& w, int t) {
  const auto hand = w.hand_position();
  csv.row(t, tidy(t * double(DoorSpec::control_dt)), tidy(w.door_angle() * deg, 1e4),
          tidy(w.latch_angle() * deg, 1e4), hand[0], hand[1], hand[2], int(w.grasp()),
          w.locked());
}

struct DoorProbeRun {
  double widest_deg = 0, widest_at_s = 0;
  bool locked_after = false;
  DoorLock::Observation first;  // what the probe saw before acting
};

// The scripted probe from `s`: reach the pull handle, grip, pull back, for the probe horizon.
DoorProbeRun door_probe(DoorLock& w, const DoorLock::State& s, std::uint64_t seed,
                        const fs::path& path) {
  w.restore(s);
  Rng rng(seed);
  DoorLockScriptedProbe policy;
  auto probe = w.probe();
  auto o = probe.reset(rng);
  DoorProbeRun run;
  run.first = o;
  lirf::CsvWriter csv(path, door_columns());
  door_row(csv, w, 0);
  for (int t = 1; t <= DoorLock::Probe::horizon; ++t) {
    o = probe.step(policy.act(o, rng, true)).observation;
    door_row(csv, w, t);
    if (w.door_angle() * deg > run.widest_deg) {
      run.widest_deg = w.door_angle() * deg;
      run.widest_at_s = t * double(DoorSpec::control_dt);
    }
  }
  run.locked_after = w.locked();
  return run;
}

// The expert from a reset, reporting when the door first closes, the knob is first held and
// the task first succeeds.
template <class D>
void door_expert(const fs::path& path, std::uint64_t seed) {
  D w;
  Rng rng(seed);
  w.reset(rng);
  std::printf("  %s expert from a reset (door open %.0f deg, latch at %.0f deg):\n", D::name,
              w.door_angle() * deg, w.latch_angle() * deg);
  DoorLockExpert expert;
  lirf::CsvWriter csv(path, door_columns());
  door_row(csv, w, 0);
  int closed = -1, knob = -1, done = -1;
  for (int t = 1; t <= D::horizon; ++t) {
    w.step(expert.act(w, rng));
    door_row(csv, w, t);
    if (closed < 0 && w.door_closed()) closed = t;
    if (knob < 0 && w.grasp() == DoorGrasp::knob) knob = t;
    if (done < 0 && w.success()) done = t;
  }
  std::printf("    door closed at step %d, knob grasped at step %d, success at step %d;"
              " after %d steps: success=%s, latch %.1f deg, holding %s\n",
              closed, knob, done, D::horizon, w.success() ? "yes" : "no", w.latch_angle() * deg,
              grasp_name(w.grasp()));
}

Figure tour_door(const fs::path& out, std::uint64_t seed) {
  std::printf("== Door: the scripted probe grips the pull handle and pulls for %d steps of %.2f s\n",
              DoorLock::Probe::horizon, double(DoorSpec::control_dt));
  // Both doors are closed and identical but for the latch: 10 deg locks, 100 deg does not,
  // and the four-arm knob looks the same at both angles.
  const btVector3 frame(btScalar(0.03), btScalar(-0.01), btScalar(0.02));
  const btVector3 hand(btScalar(-0.15), btScalar(-0.35), 0);
  const auto locked = DoorLock::make_state(frame, 0, 10 / deg, hand, 0, 0, true);
  const auto unlocked = DoorLock::make_state(frame, 0, 100 / deg, hand, 0, 0, false);
  DoorLock w;
  const fs::path pos = out / "door_probe_locked.csv", neg = out / "door_probe_unlocked.csv";
  const auto p = recorded(out, "door", true, "A closed door, latch at 10 deg: locked.", w,
                          [&] { return door_probe(w, locked, seed, pos); });
  const auto n = recorded(out, "door", false,
                          "A closed door, latch at 100 deg: not locked, and the cross knob looks the same.", w,
                          [&] { return door_probe(w, unlocked, seed, neg); });
  std::printf("  positive: closed, latch 10 deg, locked    -> widest opening %5.1f deg; %s\n",
              p.widest_deg, p.locked_after ? "still locked" : "unlocked");
  std::printf("  negative: closed, latch 100 deg, unlocked -> widest opening %5.1f deg (at %.2f s)\n",
              n.widest_deg, n.widest_at_s);
  const double d = max_abs_difference(p.first, n.first);
  if (d == 0) std::printf("  first probe observations are identical: only the pull tells them apart\n");
  else std::printf("  first probe observations differ by at most %g\n", d);
  door_expert<DoorLock>(out / "door_expert_lock.csv", seed + 1);
  door_expert<DoorClose>(out / "door_expert_close.csv", seed + 2);
  return {"door_probe", "Door: scripted probe pulls the handle", "time (s)", "door opening (deg)",
          "lines lw 2",
          {{pos, "time_s", "door_angle_deg", "locked (positive)"},
           {neg, "time_s", "door_angle_deg", "closed, unlocked (negative)"}},
          "set key center right"};
}

// ---- blocks ----------------------------------------------------------------------------------

// Height of the highest block top: 0.15 m for a standing tower of three.
double tower_height(const WeightedBlocks::State& s) {
  double top = 0;
  for (const auto& b : s.blocks) top = std::max(top, WeightedBlocks::top_of(b));
  return top;
}

struct BlocksProbeRun {
  double height_before = 0, height_after = 0;
  bool standing_after = false;
};

// The scripted probe on a tower: one poke at the base, then a wait. `path` empty: no CSV.
BlocksProbeRun blocks_probe(WeightedBlocks& w, const WeightedBlocks::State& s, std::uint64_t seed,
                            const fs::path& path) {
  w.restore(s);
  Rng rng(seed);
  WeightedBlocksScriptedProbe policy;
  policy.begin_episode();
  auto probe = w.probe();
  auto o = probe.reset(rng);
  std::optional<lirf::CsvWriter> csv;
  if (!path.empty())
    csv.emplace(path, std::vector<std::string>{"poke", "tower_height_m", "standing",
                                               "heavy_block_z_m", "poke_height_m",
                                               "poke_angle_deg", "poke_impulse_Ns"});
  auto record = [&](int t, double height, double angle, double impulse) {
    const auto st = w.state();
    if (csv)
      csv->row(t, tidy(tower_height(st)), w.standing(), tidy(st.blocks[st.heavy].origin[2]),
               height, angle, impulse);
  };
  BlocksProbeRun run;
  run.height_before = tower_height(w.state());
  record(0, NAN, NAN, NAN);
  for (int t = 1; t <= WeightedBlocks::Probe::horizon; ++t) {
    const auto a = policy.act(o, rng, true);
    o = probe.step(a).observation;
    record(t, tidy(to_range(a[0], WeightedBlocks::poke_low, WeightedBlocks::poke_high)),
           tidy(a[1] * 180.0, 1e3), tidy(to_range(a[2], 0, WeightedBlocks::max_impulse)));
  }
  run.height_after = tower_height(w.state());
  run.standing_after = w.standing();
  return run;
}

Figure tour_blocks(const fs::path& out, std::uint64_t seed) {
  std::printf("== WeightedBlocks: the scripted probe pokes the tower's base once (%.2f N s at "
              "%.1f cm, random direction), then waits\n",
              WeightedBlocksScriptedProbe::impulse, 100 * WeightedBlocksScriptedProbe::height);
  WeightedBlocks w;
  // The same seed gives the same tower geometry and poke direction; only the level of the
  // heavy block differs.
  auto tower = [&](std::uint64_t s, int heavy_level) {
    Rng rng(s);
    return w.sample_tower(rng, heavy_level);
  };
  const fs::path pos = out / "blocks_probe_heavy_bottom.csv", neg = out / "blocks_probe_heavy_top.csv";
  const auto p = recorded(out, "blocks", true, "A tower with the heavy block at the bottom.", w,
                          [&] { return blocks_probe(w, tower(seed, 0), seed, pos); });
  const auto n = recorded(out, "blocks", false, "A tower with the heavy block on top: it looks the same.", w,
                          [&] { return blocks_probe(w, tower(seed, 2), seed, neg); });
  std::printf("  positive: heavy at the bottom -> tower height %.3f -> %.3f m, %s\n",
              p.height_before, p.height_after, p.standing_after ? "standing" : "toppled");
  std::printf("  negative: heavy on top        -> tower height %.3f -> %.3f m, %s\n",
              n.height_before, n.height_after, n.standing_after ? "standing" : "toppled");
  const int towers = 10;
  int stood[2] = {0, 0};
  for (int i = 0; i < towers; ++i)
    for (int k = 0; k < 2; ++k)
      stood[k] += blocks_probe(w, tower(seed + 100 + i, 2 * k), seed + 100 + i, {}).standing_after;
  std::printf("  over %d more towers each: heavy-bottom stood %d/%d, heavy-top stood %d/%d\n",
              towers, stood[0], towers, stood[1], towers);

  // The expert: hefting tells it nothing it does not know; it reads the heavy block from the
  // state and builds on it.
  Rng rng(seed + 3);
  w.reset(rng);
  std::printf("  WeightedBlocks expert from a reset (pick-and-place primitives):\n");
  WeightedBlocksExpert expert;
  lirf::CsvWriter csv(out / "blocks_expert.csv",
                      {"step", "pick_x_m", "pick_y_m", "place_x_m", "place_y_m", "tower_height_m",
                       "standing", "success"});
  csv.row(0, NAN, NAN, NAN, NAN, tidy(tower_height(w.state())), w.standing(), w.success());
  for (int t = 1; t <= WeightedBlocks::horizon; ++t) {
    const auto a = expert.act(w, rng);
    const auto before = w.state();
    w.step(a);
    const double u = WeightedBlocks::workspace;
    csv.row(t, tidy(a[0] * u), tidy(a[1] * u), tidy(a[2] * u), tidy(a[3] * u),
            tidy(tower_height(w.state())), w.standing(), w.success());
    if (w.state() == before)  // the expert picks an empty spot once the tower stands
      std::printf("    step %d: pick at an empty spot: no-op%s\n", t, w.success() ? ", success" : "");
    else
      std::printf("    step %d: pick (%+.3f, %+.3f) -> place (%+.3f, %+.3f) m: height %.3f m%s\n",
                  t, a[0] * u, a[1] * u, a[2] * u, a[3] * u, tower_height(w.state()),
                  w.success() ? ", success" : "");
  }
  std::printf("    after %d primitives: success=%s\n", WeightedBlocks::horizon,
              w.success() ? "yes" : "no");
  return {"blocks_probe", "WeightedBlocks: scripted probe pokes the base",
          "probe step (one poke or wait, then settle)", "tower height (m)", "linespoints lw 2 pt 7",
          {{pos, "poke", "tower_height_m", "heavy at bottom (positive)"},
           {neg, "poke", "tower_height_m", "heavy on top (negative)"}},
          "set key bottom left\nset yrange [0:0.17]\nset xtics 1"};
}

// ---- valve -----------------------------------------------------------------------------------

constexpr double valve_control_dt = ScrewValve::substeps * ScrewValve::dt;

struct ValveProbeRun {
  double turn_deg = 0;
  bool engaged_after = false;
  ScrewValve::Observation first;
};

ValveProbeRun valve_probe(ScrewValve& w, const ScrewValve::State& s, std::uint64_t seed,
                          const fs::path& path) {
  w.restore(s);
  Rng rng(seed);
  ScrewValveScriptedProbe policy;
  policy.begin_episode();
  auto probe = w.probe();
  auto o = probe.reset(rng);
  ValveProbeRun run;
  run.first = o;
  const double start = w.state().valve_angle;
  lirf::CsvWriter csv(path, {"step", "time_s", "valve_angle_deg", "turn_deg", "engaged"});
  auto record = [&](int t) {
    const auto st = w.state();
    csv.row(t, tidy(t * valve_control_dt), tidy(st.valve_angle * deg, 1e4),
            tidy((st.valve_angle - start) * deg, 1e4), st.engaged);
  };
  record(0);
  for (int t = 1; t <= ScrewValve::Probe::horizon; ++t) {
    o = probe.step(policy.act(o, rng, true)).observation;
    record(t);
  }
  run.turn_deg = (w.state().valve_angle - start) * deg;
  run.engaged_after = w.state().engaged;
  return run;
}

Figure tour_valve(const fs::path& out, std::uint64_t seed) {
  std::printf("== ScrewValve: the scripted probe runs the counter-clockwise gait for %d steps of "
              "%.1f s\n", ScrewValve::Probe::horizon, valve_control_dt);
  ScrewValve w;
  Rng rng(seed);
  // A tight valve sits at 180 deg; an untouched loose one at 0 deg looks the same (4 prongs).
  const ScrewValve::State tight = w.sample_success(rng);
  ScrewValve::State loose = tight;
  loose.valve_angle = 0;
  loose.engaged = false;
  const fs::path pos = out / "valve_probe_tight.csv", neg = out / "valve_probe_loose.csv";
  const auto p = recorded(out, "valve", true, "A tightened valve (turned 180 deg, the motor holds it).", w,
                          [&] { return valve_probe(w, tight, seed, pos); });
  const auto n = recorded(out, "valve", false, "A loose valve at 0 deg: it looks like the tight one.", w,
                          [&] { return valve_probe(w, loose, seed, neg); });
  std::printf("  positive: tightened (180 deg, motor engaged) -> turned %+6.1f deg, %s\n",
              p.turn_deg, p.engaged_after ? "still tight" : "loosened");
  std::printf("  negative: loose (0 deg)                      -> turned %+6.1f deg\n", n.turn_deg);
  std::printf("  first probe observations differ by at most %.1g (sin, cos of 4 x angle)\n",
              max_abs_difference(p.first, n.first));

  Rng expert_rng(seed + 4);
  w.reset(expert_rng);
  std::printf("  ScrewValve expert from a reset (valve at %+.1f deg), clockwise gait:\n",
              w.state().valve_angle * deg);
  ScrewValveExpert expert;
  expert.begin_episode();
  lirf::CsvWriter csv(out / "valve_expert.csv", {"step", "time_s", "valve_angle_deg", "engaged"});
  csv.row(0, 0.0, tidy(w.state().valve_angle * deg, 1e4), w.state().engaged);
  int done = -1;
  for (int t = 1; t <= ScrewValve::horizon; ++t) {
    w.step(expert.act(w, expert_rng));
    csv.row(t, tidy(t * valve_control_dt), tidy(w.state().valve_angle * deg, 1e4),
            w.state().engaged);
    if (done < 0 && w.success()) done = t;
  }
  std::printf("    engaged at step %d (%.1f s); after %d steps: success=%s, valve at %.1f deg\n",
              done, done * valve_control_dt, ScrewValve::horizon, w.success() ? "yes" : "no",
              w.state().valve_angle * deg);
  return {"valve_probe", "ScrewValve: scripted probe turns counter-clockwise", "time (s)",
          "valve turn since the probe began (deg)", "lines lw 2",
          {{pos, "time_s", "turn_deg", "tightened (positive)"},
           {neg, "time_s", "turn_deg", "loose (negative)"}},
          "set key bottom left"};
}

// ---- plots -----------------------------------------------------------------------------------

// Single-quoted strings: gnuplot doubles an inner quote, the shell closes and reopens.
std::string gnuplot_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}
std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void plot(const fs::path& out, const std::vector<Figure>& figures) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::printf("gnuplot not found: skipped the plots (the CSV files have the data)\n");
    return;
  }
  const bool cairo = std::system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0;
  const fs::path script = out / "worlds_tour.gp";
  {
    std::ofstream gp(script);
    gp << "set terminal " << (cairo ? "pngcairo" : "png") << " size 800,500 noenhanced\n";
    for (const auto& f : figures) {
      // reset keeps the terminal and clears the previous figure's settings.
      gp << "reset\nset datafile separator ','\nset grid\n" << f.settings << '\n'
         << "set output " << gnuplot_quoted((out / (f.name + ".png")).string()) << '\n'
         << "set title " << gnuplot_quoted(f.title) << '\n'
         << "set xlabel " << gnuplot_quoted(f.xlabel) << '\n'
         << "set ylabel " << gnuplot_quoted(f.ylabel) << '\n'
         << "plot ";
      for (std::size_t i = 0; i < f.curves.size(); ++i) {
        const Curve& c = f.curves[i];
        gp << (i ? ", " : "") << gnuplot_quoted(c.csv.string()) << " using "
           << gnuplot_quoted(c.x) << ':' << gnuplot_quoted(c.y) << " with " << f.style
           << " title " << gnuplot_quoted(c.title);
      }
      gp << "\nunset output\n";
    }
    gp.close();
    if (!gp) throw lirf::Error("worlds_tour", "cannot write " + script.string(), "");
  }
  if (std::system(("gnuplot " + shell_quoted(script.string())).c_str()) != 0) {
    std::printf("gnuplot failed on %s: plots may be missing\n", script.string().c_str());
    return;
  }
  for (const auto& f : figures)
    std::printf("plot %s\n", (out / (f.name + ".png")).string().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  return lirf::run_program("worlds_tour", [&]() -> int {
    std::string out_text = "worlds_tour_out";
    std::uint64_t seed = 1;
    lirf::CommandLine cli("worlds_tour", "the scripted probe and expert on the three Bullet worlds, as CSV and plots");
    cli.option("--out", out_text, "the directory for the CSV files and plots");
    cli.option("--seed", seed, "the seed of every world and policy", lirf::at_least<std::uint64_t>(0));
    if (!cli.parse(argc, argv)) return 0;
    fs::create_directories(out_text);
    const fs::path out = fs::absolute(out_text);  // gnuplot resolves paths from its own working directory
    std::vector<Figure> figures;
    figures.push_back(tour_door(out, seed));
    figures.push_back(tour_blocks(out, seed));
    figures.push_back(tour_valve(out, seed));
    plot(out, figures);
    std::printf("CSV files in %s, replay pages in %s\n", out.string().c_str(), (out / "replays").string().c_str());
    return 0;
  });
}
