#pragma once
// Replay pages of an experiment's methods (lirf/viz/replay_html.hpp), written once its figures
// are final: for VICE, LIRF and LIRF+Verify, a success and a failure each.
//
// The episodes shown are new ones, on a world and random streams of their own
// (derive_seed(seed, "replay/...")), so writing the pages changes no figure, no curve and no
// checkpoint of the run. Which episode is a success is ground truth, read after each episode to
// pick what to show, as evaluation does; nothing learns from it. A method is given up to `tries`
// episodes to show both outcomes; the results page says which it did not show.
//
// annotate_replay() reads D(o_t) off every recorded frame and each probe's verdict D* the way
// the judge reads it, from the frames the probe produced: the same numbers Verify acted on.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>

#include "lirf/core/concepts.hpp"
#include "lirf/core/random.hpp"
#include "lirf/reward/probe.hpp"
#include "lirf/reward/verify.hpp"
#include "lirf/rl/rollout.hpp"
#include "lirf/viz/recording.hpp"
#include "lirf/viz/replay_html.hpp"

namespace lirf {

// D on every frame, and the judge's verdict on every probe segment.
template <class Frame, class C>
  requires Classifier<C, Frame>
ReplayAnnotations annotate_replay(const viz::Recording& r, const C& d, const Judge& judge) {
  ReplayAnnotations a;
  a.threshold = judge.threshold;
  a.verdict_rule = judge.verdict == IrfVerdict::least ? "the least D over the probe's frames"
                                                      : "D of the probe's last frame o*";
  a.d.reserve(r.frames.size());
  for (const viz::RecordedFrame& f : r.frames) {
    if (static_cast<Eigen::Index>(f.classifier_input.size()) != Frame::RowsAtCompileTime)
      throw Error("annotate_replay", "a frame's classifier input has another size than " +
                  to_text(Frame::RowsAtCompileTime), to_text(f.classifier_input.size()));
    Frame o;
    for (Eigen::Index k = 0; k < o.size(); ++k) o[k] = static_cast<Scalar>(f.classifier_input[static_cast<std::size_t>(k)]);
    a.d.push_back(static_cast<double>(d.probability(o)));
  }
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    const viz::Segment& s = r.segments[i];
    const int end = viz::segment_end(r, i);
    if (s.kind != viz::SegmentKind::probe || end <= s.first_frame) continue;
    const auto first = a.d.begin() + s.first_frame, last = a.d.begin() + end;
    const double d_star = judge.verdict == IrfVerdict::least ? *std::min_element(first, last) : a.d[end - 1];
    a.verdicts.push_back({end - 1, d_star, judge.claims_success(static_cast<Scalar>(d_star))});
  }
  return a;
}

namespace replay_detail {
// The method's episodes until one of each outcome is recorded (or `tries` are used); each found
// one becomes a page. `episode(world, rng)` runs one episode on the recorded world and returns
// its ground truth. Returns the markdown lines linking the pages.
template <class World, class C, class Episode>
std::string write_method_pages(const std::filesystem::path& out, const std::string& file_stem,
                               const std::string& title, const std::string& description, const C& d,
                               const Judge& judge, std::uint64_t seed, int tries, Episode episode) {
  World world;
  viz::Recorder recorder;
  viz::Attached<World> attached(world, recorder);
  Rng rng(seed);
  bool shown[2] = {false, false};
  std::string md = "- " + title + ":";
  for (int e = 0; e < tries && !(shown[0] && shown[1]); ++e) {
    recorder.clear();
    const bool success = episode(world, rng);
    if (shown[success]) continue;
    shown[success] = true;
    ReplayAnnotations a = annotate_replay<FrameOf<World>>(recorder.recording(), d, judge);
    const std::string outcome = success ? "success" : "failure";
    a.title = title + ": a " + outcome + " (evaluation episode " + std::to_string(e + 1) + " of this page's stream)";
    a.description = description;
    a.ground_truth = success;
    const std::string file = file_stem + "_" + outcome + ".html";
    write_replay_html(out / "replays" / file, recorder.recording(), a);
    md += " [" + outcome + "](replays/" + file + ")";
  }
  for (int k = 0; k < 2; ++k)
    if (!shown[k]) md += std::string("; no ") + (k ? "success" : "failure") + " in " + std::to_string(tries) + " episodes";
  return md + "\n";
}
}  // namespace replay_detail

// Pages for VICE (pi_T^0), LIRF (pi_T) and LIRF+Verify under `dir`/replays/, for a world that
// can be recorded; returns the results page's section linking them ("" for a world that
// cannot be recorded). After a VICE or LIRF episode the learned probe runs once, so that the
// page shows the IRF's verdict on the outcome; the ground truth is read before it.
template <InteractiveEnvironment World, class TaskPolicy0, class TaskPolicy, class ProbePolicy, class C>
std::string write_experiment_replays(const std::filesystem::path& dir, TaskPolicy0& pi_t0, TaskPolicy& pi_t,
                                     ProbePolicy& pi_r, const C& d, const VerifyConfig& verify, std::uint64_t seed,
                                     int tries = 20) {
  if constexpr (!requires(World& w, viz::Recorder* r) { viz::innermost(w).attach(r); }) {
    return {};
  } else {
    const Judge& judge = verify.judge;
    auto task_then_probe = [&](auto& policy) {
      return [&](World& world, Rng& rng) {
        RolloutOptions opt;
        rollout(world, policy, rng, opt);
        const bool success = world.success();
        run_probe(world, pi_r, rng, judge.deterministic);
        return success;
      };
    };
    Verifier<TaskPolicy, ProbePolicy, C> verifier(pi_t, pi_r, d, verify);
    auto verify_episode = [&](World& world, Rng& rng) {
      world.reset(rng);
      verifier.run(world, rng);
      return world.success();
    };
    const std::string probe_note = "After the task episode the learned probe runs once, to show the IRF's verdict "
                                   "D*; the ground truth is read before it.";
    std::string md = "\n## Replays\n\nOne page per episode, self-contained (open it in any browser, offline): the "
                     "world in 3D, the phase, D(o_t) and the verdicts, and the ground truth. New episodes on their "
                     "own random streams, picked by ground truth after each episode, so these pages change no figure "
                     "above (lirf's docs/replay.md says more).\n\n";
    md += replay_detail::write_method_pages<World>(dir, "vice", "VICE (pi_T^0)", probe_note, d, judge,
                                                   derive_seed(seed, "replay/vice"), tries, task_then_probe(pi_t0));
    md += replay_detail::write_method_pages<World>(dir, "lirf", "LIRF (pi_T)", probe_note, d, judge,
                                                   derive_seed(seed, "replay/lirf"), tries, task_then_probe(pi_t));
    md += replay_detail::write_method_pages<World>(
        dir, "lirf_verify", "LIRF+Verify",
        "Alg. 2: perform, verify with the probe, perform again until the judge claims success or the "
        "iterations run out.",
        d, judge, derive_seed(seed, "replay/lirf_verify"), tries, verify_episode);
    return md;
  }
}

}  // namespace lirf
