#pragma once
// The standard-normal noise an agent explores with, as a component of its own (after SB3's
// ActionNoise): Sac<..., Noise> draws the noise of each collected action from Noise and pushes
// it through its policy, u = mu + sigma * eps, a = tanh(u). Whatever the noise, every eps is
// N(0, 1) on its own, so each action is still distributed as pi(.|o); a noise only decides how
// successive actions of an episode relate. Only collect_action uses it: act() (evaluation,
// deployment) and the updates draw independent noise, as SAC does.
//
//   WhiteNoise     independent noise every step: SAC's, SB3's and the paper's.
//   Ar1Noise       eps_t = beta eps_{t-1} + sqrt(1 - beta^2) xi_t: successive actions lean the
//                  same way, so a move that takes several steps (turning a knob) is explored as
//                  a whole.
//   PinkLikeNoise  the sum of K AR(1) processes with beta_k = 1 - 2^-k (time scales of 1, 2, 4,
//                  ... steps), scaled by 1/sqrt(K): equal power per octave, a spectrum close to
//                  1/f over those time scales (Eberhard et al., ICLR 2023, found 1/f noise a good
//                  default between white and strongly correlated noise).
//
// A noise restarts at each episode's start: the agent calls reset() from begin_episode()
// (core/extension.hpp), which has no Rng, so reset() draws nothing and the episode's first draw
// is a fresh N(0, 1). State never carries across episodes, and a checkpoint (taken between
// episodes) needs none of it.
//
// The parameters are a noise's Config, kept in the agent's (SacConfig::noise), so that a
// checkpoint records them with the rest and a resumed run is checked against them. Each noise
// keeps its state in fixed-size vectors and allocates nothing per step.
#include <cmath>
#include <concepts>
#include <type_traits>

#include "lirf/core/error.hpp"
#include "lirf/core/extension.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

// A noise for ActDim actions: built from its Config (an AgentConfig: validate() throws
// lirf::Error naming the field, visit_fields lists the fields), reset() before each episode,
// next(rng) the noise of the episode's next action, a Vec<ActDim> of standard normals (by value
// or by reference to the noise's own, valid until the next call), drawn from rng alone.
template <class N, int ActDim>
concept ExplorationNoise = requires { typename N::Config; } && AgentConfig<typename N::Config> &&
                           std::constructible_from<N, const typename N::Config&> &&
                           requires(N& n, Rng& rng) {
                             n.reset();
                             requires std::same_as<std::remove_cvref_t<decltype(n.next(rng))>, Vec<ActDim>>;
                           };

struct WhiteNoiseConfig {
  void validate() const {}
  template <class V>
  void visit_fields(V&&) const {
    static_assert(field_count<WhiteNoiseConfig>() == 0, "WhiteNoiseConfig has a field: add it to visit_fields");
  }
};

// Independent N(0, 1) every step, drawn in the order a SquashedGaussian draws a sample's noise
// (one per action dimension), so that collecting with it draws exactly what act() draws.
template <int ActDim>
class WhiteNoise {
 public:
  using Config = WhiteNoiseConfig;
  explicit WhiteNoise(const Config& = {}) {}

  void reset() {}
  const Vec<ActDim>& next(Rng& rng) {
    for (int i = 0; i < ActDim; ++i) eps_[i] = static_cast<Scalar>(rng.normal());
    return eps_;
  }

 private:
  Vec<ActDim> eps_ = Vec<ActDim>::Zero();
};

struct Ar1NoiseConfig {
  // The correlation of successive steps' noise, in [0, 1); 0 is white noise, drawn as
  // WhiteNoise draws it. The default is the value the door experiments used.
  double beta = 0.9;

  void validate() const {
    require(std::isfinite(beta) && beta >= 0 && beta < 1, "Ar1NoiseConfig", "beta must be in [0, 1)", beta);
  }
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<Ar1NoiseConfig>() == 1, "Ar1NoiseConfig has another field: add it to visit_fields");
    v("beta", beta);
  }
};

namespace noise_detail {
// One AR(1) step with stationary unit variance, in Scalar as the policy computes: an episode's
// first draw (started false) is a fresh N(0, 1), and a process started that way stays N(0, 1).
inline void ar1_step(Scalar& eps, Scalar beta, bool started, Rng& rng) {
  const Scalar fresh = started ? std::sqrt(1 - beta * beta) : Scalar(1);
  const Scalar keep = started ? beta : Scalar(0);
  eps = keep * eps + fresh * static_cast<Scalar>(rng.normal());
}
}  // namespace noise_detail

// eps_t = beta eps_{t-1} + sqrt(1 - beta^2) xi_t with xi_t ~ N(0, 1), one process per action
// dimension; a draw per dimension and step, as WhiteNoise draws.
template <int ActDim>
class Ar1Noise {
 public:
  using Config = Ar1NoiseConfig;
  explicit Ar1Noise(const Config& cfg = {}) : beta_(static_cast<Scalar>((cfg.validate(), cfg.beta))) {}

  void reset() { started_ = false; }
  const Vec<ActDim>& next(Rng& rng) {
    for (int i = 0; i < ActDim; ++i) noise_detail::ar1_step(eps_[i], beta_, started_, rng);
    started_ = true;
    return eps_;
  }

 private:
  Scalar beta_;
  Vec<ActDim> eps_ = Vec<ActDim>::Zero();
  bool started_ = false;  // false at an episode's start
};

struct PinkLikeNoiseConfig {
  // K: the octaves, time scales of 1, 2, ..., 2^(K-1) steps, in [1, max_octaves]. One octave
  // (beta_0 = 0) is white noise, drawn as WhiteNoise draws it. The default is the value the
  // door experiments used.
  int octaves = 6;
  // The slowest octave then has a time scale of 2^15 steps, beyond any episode's length: more
  // octaves would add noise that hardly moves within one.
  static constexpr int max_octaves = 16;

  void validate() const {
    if (octaves < 1 || octaves > max_octaves)
      throw Error("PinkLikeNoiseConfig", "octaves must be in [1, " + to_text(max_octaves) + "]", to_text(octaves));
  }
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<PinkLikeNoiseConfig>() == 1,
                  "PinkLikeNoiseConfig has another field: add it to visit_fields");
    v("octaves", octaves);
  }
};

// The sum over k = 0 .. K-1 of independent AR(1) processes with beta_k = 1 - 2^-k, scaled by
// 1/sqrt(K) so that it stays N(0, 1). Each step draws octave by octave, one per action
// dimension within each.
template <int ActDim>
class PinkLikeNoise {
 public:
  using Config = PinkLikeNoiseConfig;
  explicit PinkLikeNoise(const Config& cfg = {})
      : octaves_((cfg.validate(), cfg.octaves)), root_(std::sqrt(static_cast<Scalar>(octaves_))) {}

  void reset() { started_ = false; }
  const Vec<ActDim>& next(Rng& rng) {
    for (int k = 0; k < octaves_; ++k) {
      const Scalar beta = Scalar(1) - std::ldexp(Scalar(1), -k);
      for (int i = 0; i < ActDim; ++i) noise_detail::ar1_step(state_(i, k), beta, started_, rng);
    }
    started_ = true;
    for (int i = 0; i < ActDim; ++i) {
      Scalar sum = 0;
      for (int k = 0; k < octaves_; ++k) sum += state_(i, k);
      eps_[i] = sum / root_;
    }
    return eps_;
  }

 private:
  int octaves_;
  Scalar root_;  // sqrt(K)
  Mat<ActDim, PinkLikeNoiseConfig::max_octaves> state_ = Mat<ActDim, PinkLikeNoiseConfig::max_octaves>::Zero();
  Vec<ActDim> eps_ = Vec<ActDim>::Zero();
  bool started_ = false;  // false at an episode's start
};

}  // namespace lirf
