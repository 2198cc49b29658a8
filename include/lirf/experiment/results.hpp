#pragma once
// ExperimentResults: what one run of the protocol (protocol.hpp) measured, and its three
// renderings: results.md (the tables), results.json (the same figures for programs; schema in
// docs/experiment.md) and the one summary line a program prints last. None of them carries a
// wall-clock time except the summary line's last field, `seconds=`, so that two runs of the same
// seed and build give byte-identical files (times go to times.json).
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lirf/reward/irf.hpp"
#include "lirf/reward/irf_refresh.hpp"
#include "lirf/reward/threshold.hpp"
#include "lirf/reward/verify.hpp"

namespace lirf {

struct ExperimentResults {
  std::string name;          // the program, e.g. "door_locking"
  std::string commit;        // the source the program was built from ("unknown" outside git)
  std::uint64_t seed = 1;
  int episodes = 100;        // evaluation episodes per method
  // The configuration that produced the run, as (key, value) text pairs in a fixed order.
  std::vector<std::pair<std::string, std::string>> config;

  double vice = NAN;         // pi_T^0 (VICE)
  double verify_judge_threshold = 0.5;  // the configured judge's threshold (the paper's 0.5)
  double lirf = NAN;         // pi_T (LIRF)
  VerifyEvaluation verify;             // LIRF+Verify at the configured judge (threshold 0.5)
  VerifyEvaluation verify_calibrated;  // LIRF+Verify at the calibrated threshold
  VerifyEvaluation verify_platt;       // LIRF+Verify with D Platt-calibrated, at the judge's threshold
  JudgeCalibration calibration;        // the threshold and the Platt scaling fitted on pi_R's outcomes from P and N
  IrfEvaluation irf;                   // the final pi_R on fresh positives and pi_T^0 outcomes
  IrfEvaluation irf_calibrated;        // the same examples at the calibrated threshold
  IrfEvaluation irf_platt;             // the same examples with D Platt-calibrated
  IrfEvaluation single_frame;          // D alone on the same examples (no interaction)
  std::optional<IrfEvaluation> irf_stage3;  // stage 3's pi_R, when stage 4 refreshed a copy
  // Fresh positives against failures that look exactly like them (the task's aliased_negatives):
  // the pairs only an interaction tells apart.
  std::optional<IrfEvaluation> irf_aliased, single_frame_aliased;
  IrfReport irf_report;                // stage 3's episodes and positives consumed
  int positives = 0;                   // |P| handed over at stage 1
  IrfRefreshStats refresh;
  TaskRewardStats task_reward;         // stage 4's terminal terms and Verify-aware re-performs

  // Baselines; absent when not run.
  std::optional<double> gt_state, gaifo, manual_irf, manual_irf_verify;
  long gaifo_demonstrations = 0;
  struct LambdaRow {
    double lambda = 0, lirf = 0, lirf_verify = 0;
  };
  std::vector<LambdaRow> lambda_ablation;

  std::string outcomes;  // the world's own rows about where pi_T left it (markdown), or ""

  // Wall-clock times: never in results.md or results.json.
  double train_seconds = 0, total_seconds = 0;
};

namespace results_detail {
inline std::string fixed(double v, int digits = 3) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
inline std::string fixed(const std::optional<double>& v, int digits = 3) { return v ? fixed(*v, digits) : "-"; }

// JSON numbers: the shortest text that reads back to the same double; null for NaN and
// infinities (JSON has none).
inline std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}
inline std::string number(const std::optional<double>& v) { return v ? number(*v) : "null"; }
inline std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') q += '\\', q += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      q += b;
    } else q += c;
  }
  return q + "\"";
}
inline std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
  return s + "]";
}
inline std::string irf_json(const IrfEvaluation& e) {
  return "{\"accuracy\": " + number(e.accuracy) + ", \"positive_accuracy\": " + number(e.positive_accuracy) +
         ", \"negative_accuracy\": " + number(e.negative_accuracy) + ", \"positives\": " + std::to_string(e.positives) +
         ", \"negatives\": " + std::to_string(e.negatives) +
         ", \"positives_destroyed\": " + std::to_string(e.positives_destroyed) + "}";
}
inline std::string verify_json(const VerifyEvaluation& e) {
  return "{\"success\": " + number(e.success_rate) + ", \"claimed\": " + number(e.claimed_rate) +
         ", \"false_claims\": " + number(e.false_claim_rate) + ", \"mean_iterations\": " + number(e.mean_iterations) +
         ", \"probe_completed\": " + number(e.probe_completed_rate) + ", \"probe_undid\": " + number(e.probe_undid_rate) +
         ", \"success_by_budget\": " + list(e.success_by_budget) + "}";
}
// The raw D* the Platt-calibrated judge's threshold stands for; NaN when no scaling was fitted.
inline double platt_raw_threshold(const ExperimentResults& r) {
  const VerdictCalibration& c = r.calibration.scaling;
  const double t = r.verify_judge_threshold;
  if (!std::isfinite(c.a) || !std::isfinite(c.b) || !(t > 0 && t < 1)) return NAN;
  return c.raw_threshold(t);
}
inline std::string budget_row(const char* name, const VerifyEvaluation& ev) {
  if (ev.success_by_budget.empty()) return {};
  std::string row = std::string("| ") + name + ", at most k iterations, k = 1…" +
                    std::to_string(ev.success_by_budget.size()) + " |";
  // Appended in two steps: GCC 12 warns falsely (-Wrestrict) on " " + a temporary string here.
  for (double s : ev.success_by_budget) {
    row += ' ';
    row += fixed(s, 2);
  }
  return row + " |\n";
}
}  // namespace results_detail

// The tables, in markdown.
inline std::string results_markdown(const ExperimentResults& r) {
  using results_detail::fixed;
  std::string t = "# " + r.name + ", seed " + std::to_string(r.seed) + "\n\n";
  t += "| method | success (" + std::to_string(r.episodes) + " episodes) |\n|---|---|\n";
  t += "| VICE | " + fixed(r.vice) + " |\n";
  t += "| LIRF | " + fixed(r.lirf) + " |\n";
  const auto verify_cell = [](const VerifyEvaluation& v) {
    return fixed(v.success_rate) + " (mean " + fixed(v.mean_iterations, 2) + " iterations, false claims " +
           fixed(v.false_claim_rate, 2) + "; the probe completed " + fixed(v.probe_completed_rate, 2) + ", undid " +
           fixed(v.probe_undid_rate, 2) + ")";
  };
  t += "| LIRF+Verify | " + verify_cell(r.verify) + " |\n";
  t += "| LIRF+Verify, calibrated D* > " + fixed(r.calibration.judge.threshold) + " | " +
       verify_cell(r.verify_calibrated) + " |\n";
  t += "| LIRF+Verify, D Platt-calibrated (a " + fixed(r.calibration.scaling.a, 2) + ", b " +
       fixed(r.calibration.scaling.b, 2) + "), D* > " + fixed(r.verify_judge_threshold) + " | " +
       verify_cell(r.verify_platt) + " |\n";
  if (r.gaifo)
    t += "| GAIfO (" + std::to_string(r.gaifo_demonstrations) + " demonstrations) | " + fixed(r.gaifo) + " |\n";
  if (r.manual_irf)
    t += "| Manual IRF | " + fixed(r.manual_irf) + " (with Verify " + fixed(r.manual_irf_verify) + ") |\n";
  if (r.gt_state) t += "| GT-state reward | " + fixed(r.gt_state) + " |\n";
  t += "\n";
  t += results_detail::budget_row("LIRF+Verify", r.verify);
  t += results_detail::budget_row("LIRF+Verify, calibrated", r.verify_calibrated);
  t += results_detail::budget_row("LIRF+Verify, D Platt-calibrated", r.verify_platt);
  if (!r.outcomes.empty()) t += r.outcomes;
  const auto irf_cell = [](const IrfEvaluation& e) {
    return "accuracy " + fixed(e.accuracy) + " (positives " + fixed(e.positive_accuracy) + ", negatives " +
           fixed(e.negative_accuracy) + ")";
  };
  t += "\n| IRF | " + irf_cell(r.irf) + "; single-frame D alone " + fixed(r.single_frame.accuracy) +
       "; positives destroyed by the probe " + std::to_string(r.irf.positives_destroyed) + "/" +
       std::to_string(r.irf.positives) + " |\n";
  t += "| IRF at the calibrated threshold " + fixed(r.calibration.judge.threshold) + " | " + irf_cell(r.irf_calibrated) +
       "; on P and N, where it was chosen: " + fixed(r.calibration.positive_rate) + " of P above, " +
       fixed(r.calibration.negative_rate) + " of N at or below |\n";
  t += "| IRF with D Platt-calibrated (D* > " + fixed(r.verify_judge_threshold) + ", the same as raw D* > " +
       fixed(results_detail::platt_raw_threshold(r)) + ") | " + irf_cell(r.irf_platt) + " |\n";
  if (r.irf_aliased)
    t += "| IRF on aliased pairs (fresh positives, failures that look alike) | " + irf_cell(*r.irf_aliased) +
         "; single-frame D alone " + fixed(r.single_frame_aliased->accuracy) + "; positives destroyed " +
         std::to_string(r.irf_aliased->positives_destroyed) + "/" + std::to_string(r.irf_aliased->positives) + " |\n";
  if (r.irf_stage3)
    t += "| IRF before stage 4 refreshed it | " + irf_cell(*r.irf_stage3) + "; " + std::to_string(r.refresh.refreshes) +
         " refreshes, " + std::to_string(r.refresh.probe_episodes) + " probe episodes, on " +
         std::to_string(r.refresh.outcomes) + " task outcomes |\n";
  t += "| IRF training | " + std::to_string(r.irf_report.episodes) + " episodes, " +
       std::to_string(r.irf_report.positive_episodes) + " from P; positives handed over " +
       std::to_string(r.positives + r.irf_report.positives_replaced) + " (" + std::to_string(r.positives) +
       " at stage 1, " + std::to_string(r.irf_report.positives_replaced) + " replacing destroyed ones) |\n";
  if (r.task_reward.retried > 0)
    t += "| Stage 4, Verify-aware training | " + std::to_string(r.task_reward.episodes) + " episodes, " +
         std::to_string(r.task_reward.retried) + " of them re-performs from the world as the probe left it |\n";
  if (!r.lambda_ablation.empty()) {
    t += "\n| λ | LIRF | LIRF+Verify |\n|---|---|---|\n";
    for (const auto& row : r.lambda_ablation)
      t += "| " + results_detail::number(row.lambda) + " | " + fixed(row.lirf) + " | " + fixed(row.lirf_verify) + " |\n";
  }
  return t;
}

// The same figures as JSON (schema: docs/experiment.md).
inline std::string results_json(const ExperimentResults& r) {
  using namespace results_detail;
  std::string j = "{\n  \"schema\": \"lirf-experiment-1\",\n";
  j += "  \"name\": " + quoted(r.name) + ",\n  \"commit\": " + quoted(r.commit) + ",\n";
  j += "  \"seed\": " + std::to_string(r.seed) + ",\n  \"episodes\": " + std::to_string(r.episodes) + ",\n";
  j += "  \"config\": {";
  for (std::size_t i = 0; i < r.config.size(); ++i)
    j += std::string(i ? ", " : "") + quoted(r.config[i].first) + ": " + quoted(r.config[i].second);
  j += "},\n";
  j += "  \"success\": {\"vice\": " + number(r.vice) + ", \"lirf\": " + number(r.lirf) +
       ", \"lirf_verify\": " + number(r.verify.success_rate) +
       ", \"lirf_verify_calibrated\": " + number(r.verify_calibrated.success_rate) +
       ", \"lirf_verify_platt\": " + number(r.verify_platt.success_rate) + ", \"gaifo\": " + number(r.gaifo) +
       ", \"manual_irf\": " + number(r.manual_irf) + ", \"manual_irf_verify\": " + number(r.manual_irf_verify) +
       ", \"gt_state\": " + number(r.gt_state) + "},\n";
  j += "  \"verify\": " + verify_json(r.verify) + ",\n";
  j += "  \"verify_calibrated\": " + verify_json(r.verify_calibrated) + ",\n";
  j += "  \"verify_platt\": " + verify_json(r.verify_platt) + ",\n";
  j += "  \"threshold\": {\"calibrated\": " + number(r.calibration.judge.threshold) +
       ", \"positive_rate\": " + number(r.calibration.positive_rate) +
       ", \"negative_rate\": " + number(r.calibration.negative_rate) + "},\n";
  j += "  \"platt\": {\"a\": " + number(r.calibration.scaling.a) + ", \"b\": " + number(r.calibration.scaling.b) +
       ", \"raw_threshold\": " + number(platt_raw_threshold(r)) + "},\n";
  j += "  \"irf\": " + irf_json(r.irf) + ",\n  \"irf_calibrated\": " + irf_json(r.irf_calibrated) + ",\n";
  j += "  \"irf_platt\": " + irf_json(r.irf_platt) + ",\n";
  j += "  \"single_frame\": " + irf_json(r.single_frame) + ",\n";
  j += "  \"irf_stage3\": " + (r.irf_stage3 ? irf_json(*r.irf_stage3) : std::string("null")) + ",\n";
  j += "  \"irf_aliased\": " + (r.irf_aliased ? irf_json(*r.irf_aliased) : std::string("null")) + ",\n";
  j += "  \"single_frame_aliased\": " +
       (r.single_frame_aliased ? irf_json(*r.single_frame_aliased) : std::string("null")) + ",\n";
  j += "  \"irf_training\": {\"episodes\": " + std::to_string(r.irf_report.episodes) +
       ", \"positive_episodes\": " + std::to_string(r.irf_report.positive_episodes) +
       ", \"positives\": " + std::to_string(r.positives) +
       ", \"positives_replaced\": " + std::to_string(r.irf_report.positives_replaced) + "},\n";
  j += "  \"lirf_training\": {\"episodes\": " + std::to_string(r.task_reward.episodes) +
       ", \"reperformed\": " + std::to_string(r.task_reward.retried) + "},\n";
  j += "  \"gaifo_demonstrations\": " + std::to_string(r.gaifo_demonstrations) + ",\n";
  j += "  \"lambda_ablation\": [";
  for (std::size_t i = 0; i < r.lambda_ablation.size(); ++i)
    j += std::string(i ? ", " : "") + "{\"lambda\": " + number(r.lambda_ablation[i].lambda) +
         ", \"lirf\": " + number(r.lambda_ablation[i].lirf) +
         ", \"lirf_verify\": " + number(r.lambda_ablation[i].lirf_verify) + "}";
  j += "]\n}\n";
  return j;
}

// The line a program prints last: NAME key=value ..., a method not run as "-", and the run's
// seconds as the last field (drop it and two runs of a seed compare equal).
inline std::string summary_line(const ExperimentResults& r) {
  using results_detail::fixed;
  return r.name + " vice=" + fixed(r.vice) + " lirf=" + fixed(r.lirf) + " lirf_verify=" +
         fixed(r.verify.success_rate) + " irf_accuracy=" + fixed(r.irf.accuracy) + " gaifo=" + fixed(r.gaifo) +
         " manual_irf=" + fixed(r.manual_irf) + " gt=" + fixed(r.gt_state) + " threshold=" +
         fixed(r.calibration.judge.threshold) + " lirf_verify_calibrated=" + fixed(r.verify_calibrated.success_rate) +
         " irf_accuracy_calibrated=" + fixed(r.irf_calibrated.accuracy) + " lirf_verify_platt=" +
         fixed(r.verify_platt.success_rate) + " irf_accuracy_platt=" + fixed(r.irf_platt.accuracy) +
         " seconds=" + fixed(r.total_seconds, 0);
}

}  // namespace lirf
