#pragma once
// write_replay_html(path, recording, annotations): one self-contained HTML page that replays a
// recorded episode (lirf/viz/recording.hpp) in 3D, with play / pause / step / a time slider, the
// phase of every frame (task policy, probe, re-perform k) and, under the scene and synchronised
// with it, D(o_t), each probe's verdict D* against the threshold, and the episode's ground-truth
// outcome, marked as evaluation-only.
//
// Self-contained: the page needs no network. Its 3D library is three.js, read from Debian's
// libjs-three package at the path CMake found (LIRF_THREE_JS, see cmake/lirfThree.cmake) and
// inlined; without it (or with `?renderer=canvas` in the page's address) a small canvas renderer
// of the page's own draws the same scene. Both use the page's own orbit control (drag: turn,
// wheel: zoom, double click: back to the first view). `?t=0.8` opens the page paused at 80% of
// the episode; the page reports itself in its #status element ("ok renderer=webgl", "ok
// renderer=canvas" or "error: ..."), which the browser test reads. docs/replay.md has the rest.
//
// The file is written atomically (write_text_file). Nothing here knows a physics engine.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/io/text_file.hpp"
#include "lirf/viz/recording.hpp"
#include "lirf/viz/replay_page.hpp"

namespace lirf {

// What the page says beside the scene. Every field may stay empty.
struct ReplayAnnotations {
  std::string title;        // the page's heading, e.g. "door_locking: LIRF+Verify, a failure"
  std::string description;  // a line under it
  std::vector<double> d;    // D(o_t) for every frame, or empty: no curve
  struct Verdict {
    int frame = 0;          // the probe's last frame, where its verdict is known
    double d_star = 0;
    bool claimed = false;   // the judge claimed success
  };
  std::vector<Verdict> verdicts;
  double threshold = 0.5;
  std::string verdict_rule;           // how D* is read off the probe's frames
  std::optional<bool> ground_truth;   // success() at the end: evaluation only, never learnt from
  std::string ground_truth_note;      // what success means in this world
};

struct ReplayPageOptions {
  // three.js to inline; empty or absent: the page draws with its canvas renderer.
  std::filesystem::path three_js = default_three_js();

  static std::filesystem::path default_three_js() {
#ifdef LIRF_THREE_JS
    return LIRF_THREE_JS;
#else
    return {};
#endif
  }
};

namespace replay_detail {

inline void json_string(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') out += "\\\"";
    else if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (u < 0x20 || c == '<' || c == '>' || c == '&') {
      // '<' escaped too, so that no string can close the <script> element the data sits in.
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
}

inline void json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  out += buf;
}

template <class Range>
void json_numbers(std::string& out, const Range& values) {
  out += '[';
  bool first = true;
  for (const auto v : values) {
    if (!first) out += ',';
    first = false;
    json_number(out, static_cast<double>(v));
  }
  out += ']';
}

inline const char* kind_name(viz::ShapeKind k) {
  switch (k) {
    case viz::ShapeKind::box: return "box";
    case viz::ShapeKind::sphere: return "sphere";
    case viz::ShapeKind::cylinder: return "cylinder";
    case viz::ShapeKind::capsule: return "capsule";
  }
  return "box";
}

inline void check(const viz::Recording& r, const ReplayAnnotations& a, const std::string& where) {
  if (r.frames.empty()) throw Error(where, "the recording has no frames (was a recorder attached?)", "0");
  if (r.shapes.empty()) throw Error(where, "the recording has no shapes", "0");
  for (std::size_t i = 0; i < r.frames.size(); ++i)
    if (r.frames[i].poses.size() != r.shapes.size())
      throw Error(where, "frame " + to_text(i) + " has another number of poses than the " + to_text(r.shapes.size()) +
                  " shapes", to_text(r.frames[i].poses.size()));
  if (!a.d.empty() && a.d.size() != r.frames.size())
    throw Error(where, "annotations.d must have one value per frame (" + to_text(r.frames.size()) + ")",
                to_text(a.d.size()));
  for (const auto& v : a.verdicts)
    if (v.frame < 0 || v.frame >= static_cast<int>(r.frames.size()))
      throw Error(where, "a verdict's frame is outside the recording", to_text(v.frame));
}

// The page's data, as JSON.
inline std::string data_json(const viz::Recording& r, const ReplayAnnotations& a) {
  std::string j = "{\"world\":";
  json_string(j, r.world);
  j += ",\"title\":";
  json_string(j, a.title);
  j += ",\"description\":";
  json_string(j, a.description);
  j += ",\n\"shapes\":[";
  for (std::size_t i = 0; i < r.shapes.size(); ++i) {
    const viz::BodyShape& s = r.shapes[i];
    if (i) j += ",\n";
    j += "{\"name\":";
    json_string(j, s.name);
    j += ",\"kind\":\"" + std::string(kind_name(s.kind)) + "\",\"size\":";
    json_numbers(j, s.size);
    j += ",\"colour\":";
    json_numbers(j, s.colour);
    j += s.marked ? ",\"marked\":true,\"note\":" : ",\"marked\":false,\"note\":";
    json_string(j, s.note);
    j += '}';
  }
  j += "],\n\"segments\":[";
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    const viz::Segment& s = r.segments[i];
    if (i) j += ',';
    j += std::string("{\"kind\":\"") + (s.kind == viz::SegmentKind::task ? "task" : "probe") +
         "\",\"attempt\":" + std::to_string(s.attempt) + ",\"first\":" + std::to_string(s.first_frame) + "}";
  }
  j += "],\n\"poses\":[";
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    if (f) j += ",\n";
    j += '[';
    bool first = true;
    for (const viz::Pose& p : r.frames[f].poses) {
      for (const float v : p.basis) {
        if (!first) j += ',';
        first = false;
        json_number(j, v);
      }
      for (const float v : p.origin) {
        j += ',';
        json_number(j, v);
      }
    }
    j += ']';
  }
  j += "],\n\"d\":";
  json_numbers(j, a.d);
  j += ",\"verdicts\":[";
  for (std::size_t i = 0; i < a.verdicts.size(); ++i) {
    if (i) j += ',';
    j += "{\"frame\":" + std::to_string(a.verdicts[i].frame) + ",\"d_star\":";
    json_number(j, a.verdicts[i].d_star);
    j += a.verdicts[i].claimed ? ",\"claimed\":true}" : ",\"claimed\":false}";
  }
  j += "],\"threshold\":";
  json_number(j, a.threshold);
  j += ",\"verdict_rule\":";
  json_string(j, a.verdict_rule);
  j += ",\"ground_truth\":";
  j += a.ground_truth ? (*a.ground_truth ? "true" : "false") : "null";
  j += ",\"ground_truth_note\":";
  json_string(j, a.ground_truth_note);
  j += "}";
  return j;
}

// three.js as a script element, or "" if it is not there to read.
inline std::string three_js_script(const std::filesystem::path& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) return {};
  std::string js = read_text_file(path);
  // A "</script" inside the library would end the element early (Debian's 111 has none).
  for (std::size_t at = js.find("</script"); at != std::string::npos; at = js.find("</script", at + 2))
    js.replace(at, 2, "<\\/");
  return "<script>\n" + js + "\n</script>\n";
}

}  // namespace replay_detail

// The page as text.
inline std::string replay_html(const viz::Recording& recording, const ReplayAnnotations& annotations,
                               const ReplayPageOptions& options = {}) {
  replay_detail::check(recording, annotations, "replay_html");
  std::string title = annotations.title.empty() ? recording.world + " replay" : annotations.title;
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>";
  for (const char c : title) page += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
  page += "</title>\n";
  page += viz::replay_page_head;
  page += "</head><body>\n";
  page += viz::replay_page_body;
  page += "<script type=\"application/json\" id=\"lirf-data\">\n";
  page += replay_detail::data_json(recording, annotations);
  page += "\n</script>\n";
  page += replay_detail::three_js_script(options.three_js);
  page += "<script>\n";
  page += viz::replay_page_script;
  page += "</script>\n</body></html>\n";
  return page;
}

// Writes the page to `path` atomically; lirf::Error names the path if it cannot.
inline void write_replay_html(const std::filesystem::path& path, const viz::Recording& recording,
                              const ReplayAnnotations& annotations, const ReplayPageOptions& options = {}) {
  write_text_file(path, replay_html(recording, annotations, options));
}

}  // namespace lirf
