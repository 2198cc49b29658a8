#pragma once
// SweepGrid: the runs a reproduction is made of, worlds x option values x seeds, and the cells
// it expands into. A cell is one run of one experiment program: (world, scale, lambda, variant,
// seed), a variant being a set of the program's --set settings (`variant = lirf_task.train_freq=2
// lirf_steps=1600000`; each variant line adds one, `default` is the program's own config).
// Methods are not an axis: one protocol run measures VICE, LIRF and LIRF+Verify together and
// adds each baseline on a random stream of its own (protocol.hpp), so asking for GAIfO changes no
// other figure; a method is a column every cell of the grid fills, and a cell that lacks one is
// resumed to add it (its checkpoint keeps stages 1-4).
//
// The grid is given as options (`--worlds door_locking,valve_screwing --seeds 1-5`) or as a file
// of `key = value` lines with the same keys (`worlds = door_locking`), '#' starting a comment. In
// a file, a section `[door_locking]` sets `methods` and `ablate-lambda` for that world alone, so
// that one grid holds the whole paper (the lambda table is door locking's, the door-closing table
// has no baselines). grid_text() writes a grid back as such a file, so that a report can tell
// which cells are still missing. Every bad item is a lirf::Error naming the key and the item.
//
// Cell directories: ROOT/<world>/<options>/seed-0001, <options> being "scale-0.25" plus
// "_lambda-100" and "_episodes-10" when those differ from the program's defaults, and
// "_set-KEY=VALUE+KEY=VALUE" for a variant other than the default. Cells are ordered world, then
// scale, then lambda, then variant, then seed; a cell's index in that order is what a SLURM
// array task or an MPI rank is given.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/io/parse.hpp"

namespace lirf {

// A bundled world: its program (next to `reproduce`) and what a cell of it costs, in seconds on
// one thread at --scale 1 with 100 evaluation episodes, as measured on the 2-core development
// machine (docs/results/*.md). The estimate is only for --dry-run.
struct SweepWorld {
  std::string_view name;
  double seconds_at_scale_1;
};
inline constexpr SweepWorld sweep_worlds[] = {
    {"door_locking", 1400}, {"door_closing", 900}, {"valve_screwing", 1800}, {"block_stacking", 2930}};

// A method: its name in the grid and the report, the program's flag that adds it (empty: every
// run measures it), and its cost relative to a run without baselines.
struct SweepMethod {
  std::string_view name, flag;
  double extra_cost;
};
inline constexpr SweepMethod sweep_methods[] = {
    {"vice", "", 0},        {"lirf", "", 0},      {"lirf_verify", "", 0}, {"lirf_verify_calibrated", "", 0},
    {"lirf_verify_platt", "", 0},
    {"gaifo", "--gaifo", 0.8}, {"manual_irf", "--manual-irf", 0.5}, {"gt_state", "--gt", 0.8}};
inline constexpr double lambda_ablation_cost = 0.6;  // stage 4 again, per lambda

// A variant: settings passed to the program as --set KEY=VALUE, in order (empty: its defaults).
using SweepVariant = std::vector<std::pair<std::string, std::string>>;

struct SweepCell {
  std::size_t index = 0;
  std::string world;
  double scale = 1;
  std::optional<double> lambda;
  SweepVariant settings;
  std::uint64_t seed = 1;
  std::filesystem::path dir;  // relative to the sweep's root
  // The world's columns: the grid's, or its section's.
  std::vector<std::string> methods;
  std::vector<double> ablate_lambdas;
};

struct SweepGrid {
  std::vector<std::string> worlds;
  std::vector<std::string> methods{"vice", "lirf", "lirf_verify"};
  std::vector<std::uint64_t> seeds{1};
  std::vector<double> scales{1};
  std::vector<double> lambdas;          // Eq. 2's lambda as an axis; empty: the task's own
  std::vector<double> ablate_lambdas;   // --ablate-lambda in every cell (the lambda table)
  std::vector<SweepVariant> variants;   // an axis of --set settings; empty: the defaults alone
  int episodes = 100;
  // A grid file's [world] sections: that world's methods and ablation, in place of the above.
  struct WorldSettings {
    std::optional<std::vector<std::string>> methods;
    std::optional<std::vector<double>> ablate_lambdas;
  };
  std::map<std::string, WorldSettings> per_world;

  std::vector<SweepCell> cells() const;
  // The program's flags for `cell`, after its path: --out, --seed, --scale, --threads 1, ...
  std::vector<std::string> arguments(const SweepCell& cell, const std::filesystem::path& root) const;
  // Estimated seconds of a cell on one thread, from scratch.
  double estimated_seconds(const SweepCell& cell) const;
};

namespace grid_detail {
// "a,b,c" -> {"a", "b", "c"}, spaces around items dropped; an empty item is refused.
inline std::vector<std::string> split_list(const std::string& text, const std::string& key) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    std::string item = text.substr(start, comma - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) throw Error("sweep grid", key + " has an empty item", text);
    out.push_back(item);
    start = comma + 1;
  }
  return out;
}

// The shortest text that reads back the same, for directory names and grid.txt.
inline std::string number_text(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}
}  // namespace grid_detail

// "1-5" -> 1..5, "1,3,7", "1-3,10"; seeds are at least 0, ranges ascending, no seed twice.
inline std::vector<std::uint64_t> parse_seed_list(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  for (const std::string& item : grid_detail::split_list(text, "seeds")) {
    const std::size_t dash = item.find('-', 1);
    std::uint64_t lo = 0, hi = 0;
    try {
      lo = parse_number<std::uint64_t>(std::string_view(item).substr(0, dash), "sweep grid", "seeds");
      hi = dash == std::string::npos ? lo
                                     : parse_number<std::uint64_t>(std::string_view(item).substr(dash + 1), "sweep grid", "seeds");
    } catch (const Error&) {
      throw Error("sweep grid", "seeds: every item is a seed N or a range N-M of integers >= 0", item);
    }
    if (dash != std::string::npos) {
      if (hi < lo) throw Error("sweep grid", "seeds: a range must ascend", item);
      if (hi - lo >= 100'000) throw Error("sweep grid", "seeds: a range of at most 100000 seeds", item);
    }
    for (std::uint64_t s = lo;; ++s) {
      if (std::find(seeds.begin(), seeds.end(), s) != seeds.end())
        throw Error("sweep grid", "seeds: seed " + std::to_string(s) + " is given twice", item);
      seeds.push_back(s);
      if (s == hi) break;
    }
  }
  return seeds;
}

inline std::vector<double> parse_grid_numbers(const std::string& text, const std::string& key, double lo, double hi) {
  std::vector<double> out;
  for (const std::string& item : grid_detail::split_list(text, key)) {
    const double v = parse_number<double>(item, "sweep grid", key + " item " + item);
    if (!std::isfinite(v) || v < lo || v > hi)
      throw Error("sweep grid", key + ": every item must be in [" + grid_detail::number_text(lo) + ", " +
                                    grid_detail::number_text(hi) + "]",
                  item);
    if (std::find(out.begin(), out.end(), v) != out.end()) throw Error("sweep grid", key + ": given twice", item);
    out.push_back(v);
  }
  return out;
}

// "lirf_task.train_freq=2 lirf_steps=1600000" -> its settings; "default" -> none. Keys are
// lower-case record keys, values numbers or names, so that a variant names its directory
// unambiguously ('+' joins its settings there: write 1e6, not 1e+06).
inline SweepVariant parse_variant(const std::string& text) {
  SweepVariant v;
  std::istringstream in(text);
  std::string item;
  bool is_default = false;
  while (in >> item) {
    if (item == "default") {
      is_default = true;
      continue;
    }
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw Error("sweep grid", "variant: every item is KEY=VALUE (a --set of the program), or default", item);
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_.") != std::string::npos)
      throw Error("sweep grid", "variant: a key holds only a-z, 0-9, '_' and '.'", item);
    if (value.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") !=
        std::string::npos)
      throw Error("sweep grid", "variant: a value holds only letters, digits, '_', '.' and '-'", item);
    for (const auto& [k, old] : v)
      if (k == key) throw Error("sweep grid", "variant: a key given twice", item);
    v.emplace_back(key, value);
  }
  if (is_default && !v.empty()) throw Error("sweep grid", "variant: default holds no settings", text);
  if (!is_default && v.empty()) throw Error("sweep grid", "variant: no settings (write default for the defaults)", text);
  return v;
}

inline const SweepWorld* find_sweep_world(std::string_view name) {
  for (const SweepWorld& w : sweep_worlds)
    if (w.name == name) return &w;
  return nullptr;
}
inline const SweepMethod* find_sweep_method(std::string_view name) {
  for (const SweepMethod& m : sweep_methods)
    if (m.name == name) return &m;
  return nullptr;
}

inline std::vector<std::string> parse_methods(const std::string& value) {
  std::vector<std::string> out;
  for (const std::string& m : grid_detail::split_list(value, "methods")) {
    if (find_sweep_method(m) == nullptr) {
      std::string known;
      for (const SweepMethod& k : sweep_methods) known.append(known.empty() ? "" : ", ").append(k.name);
      throw Error("sweep grid", "unknown method (one of " + known + ")", m);
    }
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  return out;
}

// Sets one key of `world`'s section: methods or ablate-lambda.
inline void set_world_key(SweepGrid& g, const std::string& world, const std::string& key, const std::string& value) {
  if (find_sweep_world(world) == nullptr) throw Error("sweep grid", "a section for an unknown world", world);
  if (key == "methods") g.per_world[world].methods = parse_methods(value);
  else if (key == "ablate-lambda") g.per_world[world].ablate_lambdas = parse_grid_numbers(value, key, 0, 1e12);
  else throw Error("sweep grid", "a [world] section sets only methods and ablate-lambda", key);
}

// Sets one key of `g` from its text; the keys of grid files and of the command line alike.
inline void set_grid_key(SweepGrid& g, const std::string& key, const std::string& value) {
  if (key == "worlds") {
    g.worlds.clear();
    for (const std::string& w : grid_detail::split_list(value, key)) {
      if (w == "all") {
        for (const SweepWorld& k : sweep_worlds) g.worlds.emplace_back(k.name);
        continue;
      }
      if (find_sweep_world(w) == nullptr) {
        std::string known;
        for (const SweepWorld& k : sweep_worlds) known.append(known.empty() ? "" : ", ").append(k.name);
        throw Error("sweep grid", "unknown world (one of " + known + ", or all)", w);
      }
      if (std::find(g.worlds.begin(), g.worlds.end(), w) != g.worlds.end())
        throw Error("sweep grid", "worlds: given twice", w);
      g.worlds.push_back(w);
    }
  } else if (key == "methods") {
    g.methods = parse_methods(value);
  } else if (key == "seeds") {
    g.seeds = parse_seed_list(value);
  } else if (key == "scale") {
    g.scales = parse_grid_numbers(value, key, 1e-6, 100);
  } else if (key == "lambda") {
    g.lambdas = parse_grid_numbers(value, key, 0, 1e12);
  } else if (key == "ablate-lambda") {
    g.ablate_lambdas = parse_grid_numbers(value, key, 0, 1e12);
  } else if (key == "variant") {
    SweepVariant v = parse_variant(value);
    if (std::find(g.variants.begin(), g.variants.end(), v) != g.variants.end())
      throw Error("sweep grid", "variant: given twice", value);
    g.variants.push_back(std::move(v));
  } else if (key == "episodes") {
    const int e = parse_number<int>(value, "sweep grid", "episodes");
    if (e < 1 || e > 100'000) throw Error("sweep grid", "episodes must be in [1, 100000]", value);
    g.episodes = e;
  } else {
    throw Error("sweep grid", "unknown key (worlds, methods, seeds, scale, lambda, ablate-lambda, variant, episodes)",
                key);
  }
}

// A grid file: `key = value` lines, '#' to the end of a line a comment, blank lines ignored.
// `where` names the file in errors, with the line number.
inline void read_grid_text(SweepGrid& g, const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line, section;
  auto trim = [](std::string s) {
    s.erase(0, s.find_first_not_of(" \t\r"));
    s.erase(s.find_last_not_of(" \t\r") + 1);
    return s;
  };
  for (int number = 1; std::getline(in, line); ++number) {
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const std::string at = where + ":" + std::to_string(number);
    if (line.front() == '[') {
      if (line.back() != ']') throw Error(at, "a section is [world]", line);
      section = trim(line.substr(1, line.size() - 2));
      if (find_sweep_world(section) == nullptr) throw Error(at, "a section for an unknown world", section);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) throw Error(at, "expected key = value", line);
    try {
      if (section.empty()) set_grid_key(g, trim(line.substr(0, eq)), trim(line.substr(eq + 1)));
      else set_world_key(g, section, trim(line.substr(0, eq)), trim(line.substr(eq + 1)));
    } catch (const Error& e) {
      throw Error(at, e.problem(), e.value());
    }
  }
}

// The grid as a file read_grid_text reads back to the same grid.
inline std::string grid_text(const SweepGrid& g) {
  using grid_detail::number_text;
  auto join = [](const auto& items, auto&& show) {
    std::string s;
    for (const auto& i : items) {
      if (!s.empty()) s += ',';
      s += show(i);  // appended: g++ 12 warns falsely on "literal" + std::string&& (GCC bug 105329)
    }
    return s;
  };
  auto same = [](const std::string& s) { return s; };
  auto num = [](double v) { return number_text(v); };
  std::string t = "# the sweep's grid (reproduce --grid reads it back)\n";
  t += "worlds = " + join(g.worlds, same) + "\n";
  t += "methods = " + join(g.methods, same) + "\n";
  t += "seeds = " + join(g.seeds, [](std::uint64_t s) { return std::to_string(s); }) + "\n";
  t += "scale = " + join(g.scales, num) + "\n";
  if (!g.lambdas.empty()) t += "lambda = " + join(g.lambdas, num) + "\n";
  if (!g.ablate_lambdas.empty()) t += "ablate-lambda = " + join(g.ablate_lambdas, num) + "\n";
  for (const SweepVariant& v : g.variants) {
    t += "variant =";
    if (v.empty()) t += " default";
    for (const auto& [key, value] : v) {
      t += ' ';
      t += key;
      t += '=';
      t += value;
    }
    t += '\n';
  }
  t += "episodes = " + std::to_string(g.episodes) + "\n";
  for (const auto& [world, w] : g.per_world) {
    t += "[" + world + "]\n";
    if (w.methods) t += "methods = " + join(*w.methods, same) + "\n";
    if (w.ablate_lambdas) t += "ablate-lambda = " + join(*w.ablate_lambdas, num) + "\n";
  }
  return t;
}

// The options part of a cell's directory name.
inline std::string cell_options_name(double scale, const std::optional<double>& lambda, int episodes,
                                     const SweepVariant& settings = {}) {
  std::string s = "scale-" + grid_detail::number_text(scale);
  if (lambda) s += "_lambda-" + grid_detail::number_text(*lambda);
  if (episodes != 100) s += "_episodes-" + std::to_string(episodes);
  for (std::size_t i = 0; i < settings.size(); ++i) {
    s += i == 0 ? "_set-" : "+";
    s += settings[i].first;
    s += '=';
    s += settings[i].second;
  }
  return s;
}

inline std::vector<SweepCell> SweepGrid::cells() const {
  if (worlds.empty()) throw Error("sweep grid", "no worlds given (worlds = door_locking,... or --worlds)", "");
  for (const auto& [world, settings] : per_world)
    if (std::find(worlds.begin(), worlds.end(), world) == worlds.end())
      throw Error("sweep grid", "a [world] section for a world not in worlds", world);
  std::vector<std::optional<double>> lambda_axis;
  if (lambdas.empty()) lambda_axis.emplace_back();
  for (double l : lambdas) lambda_axis.emplace_back(l);
  const std::vector<SweepVariant> variant_axis = variants.empty() ? std::vector<SweepVariant>(1) : variants;
  std::vector<SweepCell> out;
  for (const std::string& w : worlds)
    for (double scale : scales)
      for (const auto& lambda : lambda_axis)
        for (const SweepVariant& variant : variant_axis)
          for (std::uint64_t seed : seeds) {
            SweepCell c;
            c.index = out.size();
            c.world = w;
            c.scale = scale;
            c.lambda = lambda;
            c.settings = variant;
            c.seed = seed;
            char s[32];
            std::snprintf(s, sizeof s, "seed-%04llu", static_cast<unsigned long long>(seed));
            c.dir = std::filesystem::path(w) / cell_options_name(scale, lambda, episodes, variant) / s;
            const auto own = per_world.find(w);
            c.methods = own != per_world.end() && own->second.methods ? *own->second.methods : methods;
            c.ablate_lambdas =
                own != per_world.end() && own->second.ablate_lambdas ? *own->second.ablate_lambdas : ablate_lambdas;
            out.push_back(std::move(c));
          }
  return out;
}

inline std::vector<std::string> SweepGrid::arguments(const SweepCell& c, const std::filesystem::path& root) const {
  using grid_detail::number_text;
  std::vector<std::string> a{"--out",     (root / c.dir).string(), "--seed",     std::to_string(c.seed),
                             "--scale",   number_text(c.scale),    "--threads",  "1",
                             "--episodes", std::to_string(episodes)};
  if (c.lambda) a.insert(a.end(), {"--lambda", number_text(*c.lambda)});
  for (const auto& [key, value] : c.settings) {
    a.emplace_back("--set");
    std::string kv = key;
    kv += '=';
    kv += value;
    a.push_back(std::move(kv));
  }
  for (const std::string& m : c.methods)
    if (const SweepMethod* k = find_sweep_method(m); k && !k->flag.empty()) a.emplace_back(k->flag);
  if (!c.ablate_lambdas.empty()) {
    std::string list;
    for (double l : c.ablate_lambdas) list.append(list.empty() ? "" : ",").append(number_text(l));
    a.insert(a.end(), {"--ablate-lambda", list});
  }
  return a;
}

inline double SweepGrid::estimated_seconds(const SweepCell& c) const {
  const SweepWorld* w = find_sweep_world(c.world);
  double factor = 1;
  for (const std::string& m : c.methods)
    if (const SweepMethod* k = find_sweep_method(m)) factor += k->extra_cost;
  factor += lambda_ablation_cost * static_cast<double>(c.ablate_lambdas.size());
  // Training scales with the budget; the evaluation (about 10 s per 100 episodes and method
  // here) and the setup do not.
  const double evaluation = 10.0 * episodes / 100.0 * (1 + 0.5 * (factor - 1));
  return (w ? w->seconds_at_scale_1 : 0) * c.scale * factor + evaluation + 2;
}

}  // namespace lirf
