#pragma once
// Progress: one status line now and then for long training runs, e.g.
//   [sac] step 1234/10000 (12%) success=0.30 return=-123.4 eta 1m23s
// Lines end in '\n' (no carriage-return redrawing) so they read well in log files too. The
// formatting lives in pure functions so tests can check it without a clock.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <iostream>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "lirf/core/error.hpp"

namespace lirf {

// A named value shown as name=value; the name must outlive the call.
using ProgressField = std::pair<const char*, double>;

// Whole seconds, coarser as the span grows: 45s, 1m23s, 2h05m, 3d04h; "?" when unknown.
inline std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds >= 1e9) return ">30y";  // also keeps the conversion below in range
  const auto s = static_cast<std::int64_t>(std::llround(seconds));
  auto two = [](std::int64_t v) {
    std::string d = v < 10 ? "0" : "";
    return d += std::to_string(v);
  };
  if (s < 60) return std::to_string(s) + "s";
  if (s < 3600) return std::to_string(s / 60) + "m" + two(s % 60) + "s";
  if (s < 86400) return std::to_string(s / 3600) + "h" + two(s / 60 % 60) + "m";
  return std::to_string(s / 86400) + "d" + two(s / 3600 % 24) + "h";
}

// Enough digits to follow a curve by eye, not to reproduce it (the CSV log does that): two
// decimals for |v| < 100, one above, scientific for tiny and huge magnitudes.
inline std::string format_field_value(double v) {
  if (v == 0) v = 0;  // print -0 as 0
  char buf[64];
  const double a = std::fabs(v);
  std::to_chars_result r;
  if (std::isfinite(v) && (a >= 1e6 || (a > 0 && a < 1e-2)))
    r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 2);
  else
    r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, a >= 100 ? 1 : 2);
  return std::string(buf, r.ptr);
}

namespace progress_detail {
// "[stage] <word> S/T (P%) name=value ..."
inline std::string line(std::string_view stage, std::string_view word, std::int64_t step, std::int64_t total,
                        std::span<const ProgressField> fields) {
  std::string s = "[";
  s.append(stage).append("] ").append(word).append(" ").append(std::to_string(step));
  if (total > 0) {
    const double pct =
        std::clamp(std::floor(100.0 * static_cast<double>(step) / static_cast<double>(total)), 0.0, 100.0);
    s.append("/").append(std::to_string(total)).append(" (").append(std::to_string(static_cast<int>(pct))).append("%)");
  }
  for (const auto& [name, value] : fields) s.append(" ").append(name).append("=").append(format_field_value(value));
  return s;
}
}  // namespace progress_detail

// "[stage] step S/T (P%) name=value ... eta D". Without a positive total only "step S" is
// shown; the percentage is floored (99.9% is not "100%") and the eta is left out when unknown.
inline std::string format_progress(std::string_view stage, std::int64_t step, std::int64_t total,
                                   std::span<const ProgressField> fields,
                                   std::optional<double> eta_seconds = std::nullopt) {
  std::string s = progress_detail::line(stage, "step", step, total, fields);
  if (eta_seconds) s += " eta " + format_duration(*eta_seconds);
  return s;
}
inline std::string format_progress(std::string_view stage, std::int64_t step, std::int64_t total,
                                   std::initializer_list<ProgressField> fields = {},
                                   std::optional<double> eta_seconds = std::nullopt) {
  return format_progress(stage, step, total, std::span(fields.begin(), fields.size()), eta_seconds);
}

// "[stage] done step S/T (P%) name=value ... elapsed D"
inline std::string format_finish(std::string_view stage, std::int64_t step, std::int64_t total,
                                 std::span<const ProgressField> fields, double elapsed_seconds) {
  return progress_detail::line(stage, "done step", step, total, fields) + " elapsed " +
         format_duration(elapsed_seconds);
}
inline std::string format_finish(std::string_view stage, std::int64_t step, std::int64_t total,
                                 std::initializer_list<ProgressField> fields, double elapsed_seconds) {
  return format_finish(stage, step, total, std::span(fields.begin(), fields.size()), elapsed_seconds);
}

// Monotonic seconds since an arbitrary origin: the default clock of Progress.
inline double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class Progress {
 public:
  using Clock = std::function<double()>;  // monotonic seconds; injectable for tests

  Progress(std::string stage, std::int64_t total, std::ostream& out = std::cerr, Clock clock = steady_seconds)
      : stage_(std::move(stage)), total_(total), out_(&out), clock_(std::move(clock)) {
    require(total > 0, "Progress", "total steps must be positive", total);
    require(static_cast<bool>(clock_), "Progress", "clock must be callable", "empty");
    start_ = clock_();
  }

  // Minimum seconds between two printed lines (default 2; 0 prints every update).
  void set_interval(double seconds) {
    require(std::isfinite(seconds) && seconds >= 0, "Progress::set_interval", "interval must be finite and >= 0",
            seconds);
    interval_ = seconds;
  }

  // Prints the first update and then at most one line per interval; true if it printed.
  bool update(std::int64_t step, std::span<const ProgressField> fields) {
    if (finished_) return false;
    const double now = clock_();
    last_step_ = step;
    // The rate is measured from the first update, not from construction: set-up time and the
    // steps of a resumed run do not distort the eta.
    if (!origin_) origin_ = std::pair(step, now);
    if (printed_ && now - last_print_ < interval_) return false;
    std::optional<double> eta;
    const auto [step0, time0] = *origin_;
    if (step > step0)
      eta = (now - time0) / static_cast<double>(step - step0) * static_cast<double>(std::max<std::int64_t>(total_ - step, 0));
    *out_ << format_progress(stage_, step, total_, fields, eta) << '\n' << std::flush;
    printed_ = true;
    last_print_ = now;
    return true;
  }
  bool update(std::int64_t step, std::initializer_list<ProgressField> fields = {}) {
    return update(step, std::span(fields.begin(), fields.size()));
  }

  // Prints the closing line with the elapsed time, once; later updates print nothing.
  void finish(std::initializer_list<ProgressField> fields = {}) {
    if (finished_) return;
    finished_ = true;
    *out_ << format_finish(stage_, last_step_, total_, std::span(fields.begin(), fields.size()), elapsed()) << '\n'
          << std::flush;
  }

  double elapsed() const { return clock_() - start_; }

 private:
  std::string stage_;
  std::int64_t total_;
  std::ostream* out_;
  Clock clock_;
  double start_ = 0, interval_ = 2.0, last_print_ = 0;
  std::int64_t last_step_ = 0;
  std::optional<std::pair<std::int64_t, double>> origin_;
  bool printed_ = false, finished_ = false;
};

}  // namespace lirf
