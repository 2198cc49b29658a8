#pragma once
// What a replay page shows of an episode, recorded as the world moves: the bodies' shapes once,
// then every body's pose and the classifier's frame at every control step. No physics engine
// here: a world describes itself in these plain types (the bundled Bullet worlds do it in their
// own headers), and lirf/viz/replay_html.hpp draws them.
//
// A world that can be recorded offers
//   std::vector<viz::BodyShape> replay_shapes() const;    // once: what to draw
//   void replay_poses(std::span<viz::Pose> out) const;    // now: where each of those is
//   void attach(viz::Recorder* r);                        // nullptr detaches
// and calls its recorder, if one is attached, at the end of reset(), resume() (LIRF+Verify's
// re-perform; a world with nothing to hand back defines one that only records, or the
// re-perform's steps would count as the probe's), its probe view's reset() and every step. Whatever policy drives the world (the
// task policy, a probe, Verify's perform-verify loop, any wrapper around the world) is recorded
// the same way, and a world with no recorder attached pays one pointer test per control step.
//
// Segments: an episode is a sequence of task and probe segments. reset() starts the first task
// segment; a probe reset starts a probe segment; resume() starts the next task segment (a
// re-perform), except right after reset(), where Verify's first perform resumes the world it was
// just given: that resume replaces the reset's start frame instead.
#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"

namespace lirf::viz {

enum class ShapeKind { box, sphere, cylinder, capsule };

// One drawn part. Sizes in metres: a box's half extents; a sphere's radius (size[0]); a
// cylinder's or capsule's radius and half length of its straight part along its local z
// (size[0], size[1]). `marked`: drawn for the viewer although the policy cannot see it (the
// heavy block, the latch behind the door); `note` says why, on the page.
struct BodyShape {
  std::string name;
  ShapeKind kind = ShapeKind::box;
  std::array<double, 3> size{};
  std::array<double, 3> colour{0.7, 0.7, 0.7};  // RGB in [0, 1]
  bool marked = false;
  std::string note;
};

// Shorthands for a world's replay_shapes().
inline BodyShape box(std::string name, std::array<double, 3> half, std::array<double, 3> colour) {
  return {std::move(name), ShapeKind::box, half, colour, false, {}};
}
inline BodyShape sphere(std::string name, double radius, std::array<double, 3> colour) {
  return {std::move(name), ShapeKind::sphere, {radius, 0, 0}, colour, false, {}};
}
// Along the part's local z, as btCapsuleShapeZ: `half_length` is half the straight part.
inline BodyShape capsule(std::string name, double radius, double half_length, std::array<double, 3> colour) {
  return {std::move(name), ShapeKind::capsule, {radius, half_length, 0}, colour, false, {}};
}
inline BodyShape cylinder(std::string name, double radius, double half_length, std::array<double, 3> colour) {
  return {std::move(name), ShapeKind::cylinder, {radius, half_length, 0}, colour, false, {}};
}
// A part drawn for the viewer that the policy cannot see; `note` says so on the page.
inline BodyShape marked(BodyShape s, std::string note) {
  s.marked = true;
  s.note = std::move(note);
  return s;
}

// A part's pose in the world: rotation (row-major) and position. Float: the page needs no more.
struct Pose {
  std::array<float, 9> basis{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<float, 3> origin{};
};

enum class SegmentKind { task, probe };

struct Segment {
  SegmentKind kind = SegmentKind::task;
  int attempt = 1;  // the task segment it belongs to: 1 the task policy's, k > 1 re-perform k - 1
  int first_frame = 0;
};

// One control step: every part's pose and the frame the success classifier judges.
struct RecordedFrame {
  std::vector<Pose> poses;
  std::vector<double> classifier_input;
};

struct Recording {
  std::string world;              // the world's name, for the page
  std::vector<BodyShape> shapes;  // parts, in the order of every frame's poses
  std::vector<RecordedFrame> frames;
  std::vector<Segment> segments;  // in order; segment i ends where i + 1 begins
};

// Where a segment's frames end (one past the last).
inline int segment_end(const Recording& r, std::size_t i) {
  return i + 1 < r.segments.size() ? r.segments[i + 1].first_frame : static_cast<int>(r.frames.size());
}

// Collects a Recording from the world it is attached to. Only the world calls it.
class Recorder {
 public:
  enum class Event { reset, resume, probe_reset, step };

  // The world's name and shapes; the first attachment sets them, a later one must agree.
  void describe(std::string world, std::vector<BodyShape> shapes) {
    if (recording_.shapes.empty()) {
      recording_.world = std::move(world);
      recording_.shapes = std::move(shapes);
    } else if (shapes.size() != recording_.shapes.size()) {
      throw Error("viz::Recorder::describe", "attached to a world with another number of parts than " +
                  to_text(recording_.shapes.size()), to_text(shapes.size()));
    }
  }

  template <class World>
  void record(Event event, const World& world) {
    const int n = static_cast<int>(recording_.frames.size());
    auto& segments = recording_.segments;
    const bool fresh_start = !segments.empty() && segments.back().kind == SegmentKind::task &&
                             segments.back().first_frame == n - 1 && last_event_ == Event::reset;
    switch (event) {
      case Event::reset:
        segments.push_back({SegmentKind::task, 1, n});
        break;
      case Event::resume:
        if (fresh_start) {
          recording_.frames.pop_back();  // the same attempt, from the world as resume() left it
        } else {
          segments.push_back({SegmentKind::task, attempts() + 1, n});
        }
        break;
      case Event::probe_reset:
        segments.push_back({SegmentKind::probe, segments.empty() ? 1 : segments.back().attempt, n});
        break;
      case Event::step:
        if (segments.empty()) segments.push_back({SegmentKind::task, 1, n});  // recording began mid-episode
        break;
    }
    last_event_ = event;
    RecordedFrame f;
    f.poses.resize(recording_.shapes.size());
    world.replay_poses(std::span<Pose>(f.poses));
    const auto input = frame(world);  // lirf::frame: what the classifier judges
    f.classifier_input.assign(input.data(), input.data() + input.size());
    recording_.frames.push_back(std::move(f));
  }

  const Recording& recording() const { return recording_; }
  // Starts over with the same world and shapes (the next episode).
  void clear() {
    recording_.frames.clear();
    recording_.segments.clear();
  }

 private:
  int attempts() const {
    int k = 0;
    for (const Segment& s : recording_.segments) k = std::max(k, s.attempt);
    return k;
  }

  Recording recording_;
  Event last_event_ = Event::step;
};

// The world under wrappers such as History and TimeFeature (each exposes base()).
template <class E>
auto& innermost(E& e) {
  if constexpr (requires { e.base(); }) return innermost(e.base());
  else return e;
}

// Attaches `recorder` to the world under any wrappers for as long as this object lives.
template <class World>
class Attached {
 public:
  Attached(World& world, Recorder& recorder) : world_(innermost(world)) { world_.attach(&recorder); }
  ~Attached() { world_.attach(nullptr); }
  Attached(const Attached&) = delete;
  Attached& operator=(const Attached&) = delete;

 private:
  std::remove_reference_t<decltype(innermost(std::declval<World&>()))>& world_;
};

}  // namespace lirf::viz
