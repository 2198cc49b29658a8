#pragma once
// The probe and its judgement: running pi_R in the world's probe view, and the one rule that
// turns that run into the score D* and a claim of success. Stage 3 scores its accuracy with it
// (evaluate_irf), stage 4 pays it as Eq. 2's terminal term, LIRF+Verify (Alg. 2) stops on it,
// calibrate_threshold fits its threshold, and the IRF refresh trains the probe it runs.
//
//   run_probe      runs pi_R in world.probe() for the probe's horizon; returns o*, the frame after
//   Judge          how the run is judged: which frames (IrfVerdict), the threshold D* must exceed
//                  to claim success, and whether pi_R acts by its mode
//   probe_verdict  run_probe, then D* by the Judge
#include <algorithm>
#include <cmath>
#include <concepts>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/rl/rollout.hpp"

namespace lirf {

// Runs a probe policy in world.probe() for the probe's horizon (stopping early on a terminal
// step) and returns o*, the frame of the world afterwards. The world is left as the probe left it.
// on_frame() is called once the probe is reset and after each of its steps, to watch the frames.
template <InteractiveEnvironment World, class ProbePolicy, class OnFrame>
  requires PolicyFor<ProbePolicy, ProbeOf<World>> && std::invocable<OnFrame&>
FrameOf<World> run_probe(World& world, ProbePolicy& pi_r, Rng& rng, bool deterministic, OnFrame&& on_frame) {
  auto probe = world.probe();
  RolloutOptions opt;
  opt.deterministic = deterministic;
  rollout(probe, pi_r, rng, opt, [&](const RolloutStep<ProbeOf<World>>&) { on_frame(); });
  return frame(world);
}

template <InteractiveEnvironment World, class ProbePolicy>
  requires PolicyFor<ProbePolicy, ProbeOf<World>>
FrameOf<World> run_probe(World& world, ProbePolicy& pi_r, Rng& rng, bool deterministic = true) {
  return run_probe(world, pi_r, rng, deterministic, [] {});
}

// Which frames of a probe run make the score D*.
//   final_frame  D(o*), the frame after the probe: the paper's choice.
//   least        the least D(o_t) over the probe's frames, from its reset to o*. A door the
//                probe was seen to pull open scores as open even if the probe pushed it shut
//                again before its horizon ran out, which an imperfect pi_R does.
enum class IrfVerdict { final_frame, least };

inline const char* enum_name(IrfVerdict v) {
  switch (v) {
    case IrfVerdict::final_frame: return "final_frame";
    case IrfVerdict::least: return "least";
  }
  return "?";
}

// How a probe run is judged, wherever it is judged. The defaults are the paper's: D(o*) with
// pi_R acting by its mode, success claimed when D* > 0.5 (Alg. 2, Table 2). A D that is not
// calibrated on the frames a probe leaves behind calls for another threshold (threshold.hpp).
struct Judge {
  IrfVerdict verdict = IrfVerdict::final_frame;
  Scalar threshold = Scalar(0.5);  // D* above this claims success
  bool deterministic = true;       // pi_R acts by its mode, as in evaluation

  bool claims_success(Scalar d_star) const { return d_star > threshold; }

  // `where` names the configuration that holds this judge, for the error.
  void validate(const char* where = "Judge") const {
    const int k = static_cast<int>(verdict);
    require(k == 0 || k == 1, where, "verdict must be IrfVerdict::final_frame or IrfVerdict::least", k);
    require(std::isfinite(threshold) && threshold >= 0 && threshold < 1, where, "threshold must be in [0, 1)",
            threshold);
  }

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<Judge>() == 3, "Judge has another field: add it to visit_fields");
    v("verdict", verdict);
    v("threshold", threshold);
    v("deterministic", deterministic);
  }
};

// Runs pi_R as run_probe does and returns D* by the judge. The world is left as the probe left it.
template <InteractiveEnvironment World, class ProbePolicy, class C>
  requires PolicyFor<ProbePolicy, ProbeOf<World>> && Classifier<C, FrameOf<World>>
Scalar probe_verdict(World& world, ProbePolicy& pi_r, const C& d, Rng& rng, const Judge& judge = {}) {
  judge.validate("probe_verdict");
  if (judge.verdict == IrfVerdict::final_frame) return d.probability(run_probe(world, pi_r, rng, judge.deterministic));
  Scalar least = 1;
  run_probe(world, pi_r, rng, judge.deterministic, [&] { least = std::min(least, d.probability(frame(world))); });
  return least;
}

}  // namespace lirf
