#pragma once
// The figures the LIRF paper reports (Chen et al., CoRL 2022), for the report to print beside
// what a sweep measured: Table 1 (task success), Table 2 (IRF accuracy), the lambda ablation
// (appendix, door locking, LIRF) and the door-closing table (appendix). Each figure is a mean and,
// where the paper gives one, its "±" (NaN where it gives none). A method the paper did not run
// on a world (Manual IRF on door locking) has no entry.
#include <cmath>
#include <optional>
#include <string_view>

namespace lirf {

struct PaperFigure {
  std::string_view table;   // "table1", "table2", "lambda", "door_closing"
  std::string_view world;   // the program's name
  std::string_view method;  // results.json's name ("lirf", "irf_accuracy", or the lambda's text)
  double mean, spread;
};

inline constexpr PaperFigure paper_figures[] = {
    {"table1", "door_locking", "vice", 0.032, 0.015},
    {"table1", "door_locking", "lirf", 0.640, 0.053},
    {"table1", "door_locking", "lirf_verify", 0.958, 0.007},
    {"table1", "door_locking", "gaifo", 0.112, 0.024},
    {"table1", "door_locking", "gt_state", 0.714, 0.047},
    {"table1", "block_stacking", "vice", 0.310, 0.056},
    {"table1", "block_stacking", "lirf", 0.846, 0.027},
    {"table1", "block_stacking", "lirf_verify", 0.884, 0.018},
    {"table1", "block_stacking", "gaifo", 0.275, 0.043},
    {"table1", "block_stacking", "manual_irf", 0.613, 0.058},
    {"table1", "block_stacking", "gt_state", 0.956, 0.021},
    {"table1", "valve_screwing", "vice", 0.02, NAN},
    {"table1", "valve_screwing", "lirf", 0.82, NAN},
    {"table1", "valve_screwing", "lirf_verify", 0.99, NAN},
    {"table1", "valve_screwing", "gaifo", 0.0, NAN},
    {"table1", "valve_screwing", "manual_irf", 0.85, NAN},
    {"table1", "valve_screwing", "gt_state", 0.87, NAN},
    {"table2", "door_locking", "irf_accuracy", 0.992, 0.006},
    {"table2", "block_stacking", "irf_accuracy", 0.852, 0.023},
    {"table2", "valve_screwing", "irf_accuracy", 0.98, NAN},
    {"lambda", "door_locking", "10", 0.32, NAN},
    {"lambda", "door_locking", "100", 0.54, NAN},
    {"lambda", "door_locking", "1000", 0.64, NAN},
    {"lambda", "door_locking", "10000", 0.62, NAN},
    {"door_closing", "door_closing", "vice", 1.0, NAN},
    {"door_closing", "door_closing", "lirf", 0.99, NAN},
};

inline std::optional<PaperFigure> paper_figure(std::string_view table, std::string_view world, std::string_view method) {
  for (const PaperFigure& f : paper_figures)
    if (f.table == table && f.world == world && f.method == method) return f;
  return std::nullopt;
}

}  // namespace lirf
