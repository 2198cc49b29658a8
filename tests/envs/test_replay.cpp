// Replay recording (lirf/viz/recording.hpp) on the bundled worlds, the page writer
// (lirf/viz/replay_html.hpp) and the experiment's annotations (lirf/experiment/replays.hpp).
// What the page looks like in a browser is tests/browser/check_replay_pages.py's job.
#include <doctest/doctest.h>

#include <string>

#include "lirf/core/history.hpp"
#include "lirf/core/time_feature.hpp"
#include "lirf/envs/bullet/blocks.hpp"
#include "lirf/envs/bullet/door.hpp"
#include "lirf/envs/bullet/valve.hpp"
#include "lirf/experiment/replays.hpp"
#include "lirf/viz/replay_html.hpp"
#include "../support/error_text.hpp"
#include "../support/temp_dir.hpp"

using namespace lirf;

namespace {

template <class World>
typename World::Action constant_action(double v) {
  typename World::Action a;
  a.setConstant(Scalar(v));
  return a;
}

// Reset, `task_steps` steps of a constant action, then a probe reset and `probe_steps` probe
// steps whose action alternates in sign.
template <class World>
void task_then_probe(World& w, Rng& rng, int task_steps, int probe_steps, double probe_action) {
  w.reset(rng);
  for (int t = 0; t < task_steps; ++t) w.step(constant_action<World>(0.2));
  auto probe = w.probe();
  probe.reset(rng);
  for (int t = 0; t < probe_steps; ++t) probe.step(constant_action<ProbeOf<World>>(t % 2 ? -probe_action : probe_action));
}

// The same episode with and without a recorder: every observation the same, bit for bit.
template <class World>
void recording_changes_nothing() {
  auto run = [](bool record) {
    World w;
    viz::Recorder recorder;
    if (record) w.attach(&recorder);
    Rng rng(5);
    std::vector<typename World::Observation> seen{w.reset(rng)};
    for (int t = 0; t < 3; ++t) seen.push_back(w.step(constant_action<World>(0.3 - 0.2 * t)).observation);
    auto probe = w.probe();
    seen.push_back(probe.reset(rng));
    seen.push_back(probe.step(constant_action<ProbeOf<World>>(0.5)).observation);
    return seen;
  };
  const auto plain = run(false), recorded = run(true);
  REQUIRE(plain.size() == recorded.size());
  for (std::size_t i = 0; i < plain.size(); ++i) CHECK((plain[i].array() == recorded[i].array()).all());
}

// A classifier of the valve's frame (sin 4 theta, cos 4 theta): D = (1 + cos 4 theta) / 2.
struct CosClassifier {
  using Observation = envs::ScrewValve::Frame;
  Scalar logit(const Observation& o) const { return o[1]; }
  Scalar probability(const Observation& o) const { return (1 + o[1]) / 2; }
};

}  // namespace

TEST_CASE("a recorder sees the task policy, the probe and the re-perform as segments") {
  envs::DoorLock w;
  viz::Recorder recorder;
  w.attach(&recorder);
  Rng rng(1);
  task_then_probe(w, rng, 3, 2, -0.3);
  w.resume(rng);
  w.step(constant_action<envs::DoorLock>(0.1));
  w.attach(nullptr);
  w.step(constant_action<envs::DoorLock>(0.1));  // detached: not recorded

  const viz::Recording& r = recorder.recording();
  CHECK(r.world == "DoorLock");
  CHECK(r.shapes.size() == w.replay_shapes().size());
  REQUIRE(r.frames.size() == 9);
  REQUIRE(r.segments.size() == 3);
  CHECK((r.segments[0].kind == viz::SegmentKind::task && r.segments[0].attempt == 1 && r.segments[0].first_frame == 0));
  CHECK((r.segments[1].kind == viz::SegmentKind::probe && r.segments[1].attempt == 1 && r.segments[1].first_frame == 4));
  CHECK((r.segments[2].kind == viz::SegmentKind::task && r.segments[2].attempt == 2 && r.segments[2].first_frame == 7));
  CHECK(viz::segment_end(r, 2) == 9);
  for (const auto& f : r.frames) {
    CHECK(f.poses.size() == r.shapes.size());
    CHECK(f.classifier_input.size() == 10);  // the door's Frame
  }
  // The hand is the last part; it moved towards +x, +y, +z in the first steps.
  CHECK(r.frames[3].poses.back().origin[0] > r.frames[0].poses.back().origin[0]);
}

TEST_CASE("the blocks' re-perform is a task segment of its own, though nothing is handed back") {
  envs::WeightedBlocks w;
  viz::Recorder recorder;
  w.attach(&recorder);
  Rng rng(7);
  task_then_probe(w, rng, 1, 1, 0.2);
  const auto before = w.observe();
  CHECK((lirf::resume(w, rng).array() == before.array()).all());
  w.step(constant_action<envs::WeightedBlocks>(-0.1));
  const viz::Recording& r = recorder.recording();
  REQUIRE(r.segments.size() == 3);
  CHECK((r.segments[2].kind == viz::SegmentKind::task && r.segments[2].attempt == 2 && r.segments[2].first_frame == 4));
  CHECK(r.frames.size() == 6);
}

TEST_CASE("Verify's first perform resumes the world it was just reset to: one task segment") {
  envs::ScrewValve w;
  viz::Recorder recorder;
  w.attach(&recorder);
  Rng rng(2);
  w.reset(rng);
  w.resume(rng);
  w.step(constant_action<envs::ScrewValve>(0.1));
  const viz::Recording& r = recorder.recording();
  REQUIRE(r.segments.size() == 1);
  CHECK(r.frames.size() == 2);
  CHECK(r.segments[0].attempt == 1);
}

TEST_CASE("a recorder reaches the world under History and TimeFeature, and detaches with the scope") {
  using Wrapped = TimeFeature<History<envs::ScrewValve, 2>, ProbeClock::none>;
  Wrapped w;
  viz::Recorder recorder;
  Rng rng(3);
  {
    viz::Attached<Wrapped> attached(w, recorder);
    w.reset(rng);
    w.step(constant_action<Wrapped>(0.2));
  }
  w.step(constant_action<Wrapped>(0.2));
  CHECK(recorder.recording().frames.size() == 2);
  CHECK(recorder.recording().world == "ScrewValve");
}

TEST_CASE("recording changes no observation of the door") { recording_changes_nothing<envs::DoorLock>(); }
TEST_CASE("recording changes no observation of the blocks") { recording_changes_nothing<envs::WeightedBlocks>(); }
TEST_CASE("recording changes no observation of the valve") { recording_changes_nothing<envs::ScrewValve>(); }

TEST_CASE("the blocks draw the heavy block first whichever block is heavy") {
  envs::WeightedBlocks w;
  viz::Recorder recorder;
  w.attach(&recorder);
  Rng rng(4);
  w.reset(rng);
  const auto s = w.state();
  const viz::Recording& r = recorder.recording();
  REQUIRE(r.shapes.size() == 8);
  CHECK(r.shapes[5].marked);
  CHECK(r.shapes[5].name.find("heavy") != std::string::npos);
  CHECK(r.frames[0].poses[5].origin[0] == float(s.blocks[s.heavy].origin[0]));
  CHECK(r.frames[0].poses[5].origin[1] == float(s.blocks[s.heavy].origin[1]));
}

TEST_CASE("annotate_replay reads D on every frame and each probe's verdict as the judge does") {
  envs::ScrewValve w;
  viz::Recorder recorder;
  w.attach(&recorder);
  Rng rng(6);
  task_then_probe(w, rng, 1, 3, -0.8);
  const viz::Recording& r = recorder.recording();
  CosClassifier d;
  Judge least;
  least.verdict = IrfVerdict::least;
  least.threshold = Scalar(0.3);
  const ReplayAnnotations a = annotate_replay<envs::ScrewValve::Frame>(r, d, least);
  REQUIRE(a.d.size() == r.frames.size());
  for (std::size_t i = 0; i < r.frames.size(); ++i)
    CHECK(a.d[i] == double((1 + Scalar(r.frames[i].classifier_input[1])) / 2));
  REQUIRE(a.verdicts.size() == 1);
  CHECK(a.verdicts[0].frame == static_cast<int>(r.frames.size()) - 1);
  double lowest = 1;
  for (std::size_t i = 2; i < a.d.size(); ++i) lowest = std::min(lowest, a.d[i]);
  CHECK(a.verdicts[0].d_star == lowest);
  CHECK(a.verdicts[0].claimed == (lowest > 0.3));
  CHECK(a.threshold == doctest::Approx(0.3));
  const ReplayAnnotations f = annotate_replay<envs::ScrewValve::Frame>(r, d, Judge{});
  CHECK(f.verdicts[0].d_star == a.d.back());
}

TEST_CASE("the page holds the data, names its renderer and escapes what could end its script") {
  viz::Recording r;
  r.world = "Toy";
  r.shapes = {viz::box("a </script> box", {0.1, 0.1, 0.1}, {1, 0, 0}), viz::sphere("ball", 0.05, {0, 0, 1})};
  r.segments = {{viz::SegmentKind::task, 1, 0}};
  for (int t = 0; t < 3; ++t) {
    viz::RecordedFrame f;
    f.poses.resize(2);
    f.poses[1].origin = {float(0.1 * t), 0, 0};
    r.frames.push_back(f);
  }
  ReplayAnnotations a;
  a.title = "Toy <b>";
  a.d = {0.1, 0.5, 0.9};
  a.ground_truth = true;
  ReplayPageOptions no_three;
  no_three.three_js.clear();
  const std::string page = replay_html(r, a, no_three);
  CHECK(page.find("a \\u003c/script\\u003e box") != std::string::npos);
  CHECK(page.find("a </script> box") == std::string::npos);
  CHECK(page.find("<title>Toy &lt;b></title>") != std::string::npos);
  CHECK(page.find("\"ground_truth\":true") != std::string::npos);
  CHECK(page.find("\"d\":[0.1,0.5,0.9]") != std::string::npos);
  CHECK(page.find("id=\"status\"") != std::string::npos);
  CHECK(page.find("<script>\n") == page.rfind("<script>\n"));  // one script of its own: no library without a path
  const std::string with_three = replay_html(r, a);
  if (!ReplayPageOptions::default_three_js().empty()) CHECK(with_three.size() > page.size() + 100'000);

  TempDir dir("replay_page");
  const auto path = dir.path / "sub" / "toy.html";
  write_replay_html(path, r, a, no_three);
  CHECK(read_text_file(path) == page);
}

TEST_CASE("the page writer refuses a recording it cannot draw, naming what is wrong") {
  viz::Recording r;
  ReplayAnnotations a;
  CHECK(error_text([&] { (void)replay_html(r, a); }).find("no frames") != std::string::npos);
  r.shapes = {viz::box("b", {0.1, 0.1, 0.1}, {1, 1, 1})};
  r.frames.resize(2);
  r.frames[0].poses.resize(1);
  r.frames[1].poses.resize(2);
  CHECK(error_text([&] { (void)replay_html(r, a); }).find("frame 1 has another number of poses") != std::string::npos);
  r.frames[1].poses.resize(1);
  a.d = {0.5};
  CHECK(error_text([&] { (void)replay_html(r, a); }).find("one value per frame (2)") != std::string::npos);
}
