#pragma once
// The extension points: what a learner, a reward, a world's state and a saved component of your
// own must offer to join lirf's training loop (rl/loop.hpp) and the composed pipeline
// (reward/pipeline.hpp). The world's own contracts (Environment and its refinements) are in
// concepts.hpp. As there, a type that does not conform fails with the concept's name.
//
// Optional hooks are declared here, each as a concept of its own with the one function that
// calls it; lirf's loops call those functions and never probe a type for a member themselves.
#include <concepts>
#include <type_traits>

#include "lirf/core/concepts.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

// ---- Policies' optional hook ------------------------------------------------------------------

// A policy (or agent, or expert) with state across the steps of an episode: begin_episode() is
// called before every episode begins, before the world is reset or resumed (Sac restarts its
// exploration noise there, rl/exploration_noise.hpp). It must not draw random numbers: it is
// given no Rng.
template <class P>
concept EpisodeAware = requires(P& p) { p.begin_episode(); };

template <class P>
void begin_episode(P& p) {
  if constexpr (EpisodeAware<P>) p.begin_episode();
}

// ---- Agent ------------------------------------------------------------------------------------

// A learner that lirf::train can drive in world E. It is a Policy on E's observations:
// act(o, rng, deterministic) is what it does when deployed or evaluated. In training the loop
// asks collect_action(o, rng) for the action it explores with, hands it every transition as
// observe(o, a, r, o2, terminal) with the reward r the RewardSource paid (terminal: the episode
// ended for good; reaching the horizon is a truncation and is not terminal), and then calls
// train_step(rng) once, where it may learn. All its randomness comes from the Rng passed in.
// It may be EpisodeAware.
template <class A, class E>
concept Agent = PolicyFor<A, E> &&
    requires(A& a, const typename E::Observation& o, const typename E::Action& u, Scalar r, Rng& rng) {
      { a.collect_action(o, rng) } -> std::same_as<typename E::Action>;
      a.observe(o, u, r, o, bool{});
      a.train_step(rng);
    };

// The configuration an agent is built from: a copyable value whose validate() throws lirf::Error
// (naming the field and the value) when a setting is out of range, and whose visit_fields(v)
// lists every field (core/fields.hpp), so that a checkpoint records the configuration that
// produced it and a resumed run is checked against it.
template <class C>
concept AgentConfig = std::copyable<C> && VisitsFields<C> && requires(const C& c) { c.validate(); };

// An agent the pipeline can build for itself: it names its configuration type A::Config and is
// constructed as A(config, rng), drawing its initial parameters from rng and from nothing else,
// so that the same config and seed build the same agent. (Sac<...>::Config is SacConfig, or
// BasicSacConfig<Noise::Config> for another exploration noise.)
template <class A>
concept Configurable = requires { typename A::Config; } && AgentConfig<typename A::Config> &&
                       std::constructible_from<A, const typename A::Config&, Rng&>;

// ---- RewardSource -----------------------------------------------------------------------------

// What the training loop pays the agent: reward(env, step, t, last) for the transition just
// taken, with `t` counting the episode's steps from 1 and `last` true on its final step (a
// terminal step or the horizon). It may read and, at the last step, move the world (Eq. 2 runs
// the probe there); the loop resets or resumes it next. Two hooks are optional:
//   ResumingRewardSource      resume_next(env) -> bool is asked before every episode, the first
//                             included: true begins it from the world as it is (lirf::resume)
//                             instead of env.reset() (Verify-aware training, task_reward.hpp);
//   EpisodeAwareRewardSource  begin_episode(env) is called before every episode, before the
//                             world is reset or resumed.
template <class R, class E>
concept RewardSource = Environment<E> &&
    requires(R& r, E& env, const Step<typename E::Observation>& s, int t, bool last) {
      { r.reward(env, s, t, last) } -> std::convertible_to<Scalar>;
    };

template <class R, class E>
concept ResumingRewardSource =
    RewardSource<R, E> && requires(R& r, E& env) { { r.resume_next(env) } -> std::convertible_to<bool>; };

template <class R, class E>
concept EpisodeAwareRewardSource = RewardSource<R, E> && requires(R& r, E& env) { r.begin_episode(env); };

template <class R, class E>
  requires RewardSource<R, E>
bool resume_next(R& reward, E& env) {
  if constexpr (ResumingRewardSource<R, E>) return static_cast<bool>(reward.resume_next(env));
  else return false;
}

template <class R, class E>
  requires RewardSource<R, E>
void begin_episode(R& reward, E& env) {
  if constexpr (EpisodeAwareRewardSource<R, E>) reward.begin_episode(env);
}

// ---- SerializableState ------------------------------------------------------------------------

// Specialise for a State that is neither an Eigen vector nor has the member codec below:
//   static Eigen::VectorXd to_vector(const S&);  static S from_vector(const Eigen::VectorXd&);
template <class S>
struct StateCodec;

namespace codec_detail {
template <class S>
concept EigenVector = std::is_base_of_v<Eigen::PlainObjectBase<S>, S> && S::ColsAtCompileTime == 1;
template <class S>
concept MemberCodec = requires(const S& s, const Eigen::VectorXd& v) {
  { s.to_vector() } -> std::convertible_to<Eigen::VectorXd>;
  { S::from_vector(v) } -> std::same_as<S>;
};
template <class S>
concept SpecialisedCodec = requires(const S& s, const Eigen::VectorXd& v) {
  { StateCodec<S>::to_vector(s) } -> std::convertible_to<Eigen::VectorXd>;
  { StateCodec<S>::from_vector(v) } -> std::same_as<S>;
};
}  // namespace codec_detail

// A world's State that a checkpoint can hold (the pipeline saves P and N as states). It is an
// Eigen column vector, or has `Eigen::VectorXd to_vector() const` and `static S
// from_vector(const Eigen::VectorXd&)`, or a StateCodec<S> specialisation. Every state of a
// world must serialise to the same length, and from_vector(to_vector(s)) must restore a state
// that behaves as s does (doubles hold float and double fields exactly).
template <class S>
concept SerializableState =
    codec_detail::EigenVector<S> || codec_detail::MemberCodec<S> || codec_detail::SpecialisedCodec<S>;

// ---- Checkpointable ---------------------------------------------------------------------------

// A component whose learned numbers can be saved, loaded and copied (Sac, SuccessClassifier).
// visit_state(v) calls v(name, ParamsRef) for every learned parameter vector, and
// visit_optimisers(v) calls v(name, Adam&) for every optimiser (nn/adam.hpp; a learner without
// one visits none): the same names in the same order on every call and every instance of the
// type, since saving, loading and copying pair them up by that order. Loading writes through
// the references; anything derived from those numbers must follow them.
template <class L>
concept Checkpointable = requires(L& l) {
  l.visit_state([](const char*, ParamsRef) {});
  l.visit_optimisers([](const char*, auto&) {});
};

}  // namespace lirf
