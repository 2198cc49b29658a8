#pragma once
// Saving and loading what the LIRF stages produce, on top of io/checkpoint.hpp: every network's
// parameters and optimiser state (Adam moments and step count) of anything with Sac-style
// visit_state / visit_optimisers (Sac, SuccessClassifier), and the stage results P and N as
// matrices of states. Floats are stored as their bits, so a round trip is bit-exact.
//
// States are serialised through the StateCodec customisation point (SerializableState,
// core/extension.hpp). Doubles hold float and double states exactly. (lirf::Rng has no state
// accessors, so random streams are not saved: the pipeline derives each stage's stream from
// its seed instead.)
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/extension.hpp"
#include "lirf/io/checkpoint.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/network.hpp"
#include "lirf/reward/classifier.hpp"

namespace lirf {

template <SerializableState S>
Eigen::VectorXd to_vector(const S& s) {
  if constexpr (codec_detail::SpecialisedCodec<S>) return StateCodec<S>::to_vector(s);
  else if constexpr (codec_detail::MemberCodec<S>) return s.to_vector();
  else return s.template cast<double>();
}

template <SerializableState S>
S from_vector(const Eigen::VectorXd& v) {
  if constexpr (codec_detail::SpecialisedCodec<S>) return StateCodec<S>::from_vector(v);
  else if constexpr (codec_detail::MemberCodec<S>) return S::from_vector(v);
  else {
    if (S::RowsAtCompileTime != Eigen::Dynamic && v.size() != S::RowsAtCompileTime)
      throw Error("from_vector", "state size differs from the State type's " + to_text(S::RowsAtCompileTime),
                  to_text(v.size()));
    return v.template cast<typename S::Scalar>();
  }
}

// A set of states as one double matrix, a state per column.
template <SerializableState S>
void put_states(CheckpointWriter& w, const std::string& name, const std::vector<S>& states) {
  Eigen::MatrixXd m;
  for (std::size_t j = 0; j < states.size(); ++j) {
    const Eigen::VectorXd v = lirf::to_vector(states[j]);
    if (j == 0) m.resize(v.size(), static_cast<Eigen::Index>(states.size()));
    if (v.size() != m.rows())
      throw Error("put_states(" + name + ")", "states serialise to different sizes", to_text(v.size()));
    m.col(static_cast<Eigen::Index>(j)) = v;
  }
  w.put(name, m);
}

template <SerializableState S>
std::vector<S> get_states(const CheckpointReader& r, const std::string& name) {
  const auto m = r.get<Eigen::MatrixXd>(name);
  std::vector<S> states;
  states.reserve(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index j = 0; j < m.cols(); ++j) states.push_back(lirf::from_vector<S>(m.col(j)));
  return states;
}

inline void put_adam(CheckpointWriter& w, const std::string& prefix, const Adam& a) {
  w.put(prefix + "/m", a.first_moment());
  w.put(prefix + "/v", a.second_moment());
  w.put_int(prefix + "/t", a.steps());
}
// Adam::set_state refuses a state the next step could not take (an overflowing step count, a
// NaN or negative moment); the error is told again here with the entry and the file it came from.
inline void get_adam(const CheckpointReader& r, const std::string& prefix, Adam& a) {
  const auto m = r.get<Vector>(prefix + "/m");
  const auto v = r.get<Vector>(prefix + "/v");
  try {
    a.set_state(m, v, r.get_int(prefix + "/t"));
  } catch (const Error& e) {
    throw Error(r.where(), "entry '" + prefix + "': " + e.problem(), e.value());
  }
}

// <prefix>/<name> for every parameter vector, <prefix>/opt/<name>/{m,v,t} for every optimiser.
template <Checkpointable L>
void save_learner(CheckpointWriter& w, const std::string& prefix, L& learner) {
  learner.visit_state([&](const char* name, ParamsRef p) { w.put(prefix + "/" + name, p); });
  learner.visit_optimisers([&](const char* name, Adam& a) { put_adam(w, prefix + "/opt/" + name, a); });
}

// Loads in place. Sizes must match the learner's (a network of another shape is an error), and
// every number must be finite: a NaN loaded here would only surface as a failure much later,
// in training or evaluation. On an error the learner may be left partly overwritten.
template <Checkpointable L>
void load_learner(const CheckpointReader& r, const std::string& prefix, L& learner) {
  learner.visit_state([&](const char* name, ParamsRef p) {
    const std::string key = prefix + "/" + name;
    r.get_into(key, p);
    require_finite(p, r.where(), "entry '" + key + "'");
  });
  learner.visit_optimisers([&](const char* name, Adam& a) { get_adam(r, prefix + "/opt/" + name, a); });
}

// Copies every parameter vector and optimiser state of one learner into another of the same
// type (fine-tuning pi_T from pi_T^0 without copying its replay buffer).
template <Checkpointable L>
void copy_learner(L& from, L& to) {
  std::vector<ParamsRef> params;
  std::vector<Adam*> opts;
  from.visit_state([&](const char*, ParamsRef p) { params.push_back(p); });
  from.visit_optimisers([&](const char*, Adam& a) { opts.push_back(&a); });
  std::size_t i = 0, k = 0;
  to.visit_state([&](const char*, ParamsRef p) { p = params.at(i++); });
  to.visit_optimisers([&](const char*, Adam& a) {
    const Adam& src = *opts.at(k++);
    a.set_state(src.first_moment(), src.second_moment(), src.steps());
  });
}

// A classifier's frame buffers (its training data), for resuming VICE or GAIfO mid-training;
// the networks go through save_learner.
template <Network Net>
void save_frames(CheckpointWriter& w, const std::string& prefix, const SuccessClassifier<Net>& c) {
  w.put(prefix + "/positives", c.positives().contents());
  w.put_int(prefix + "/positives_next", c.positives().next());
  w.put(prefix + "/negatives", c.negatives().contents());
  w.put_int(prefix + "/negatives_next", c.negatives().next());
  w.put_int(prefix + "/updates", c.stats().updates);
}
template <Network Net>
void load_frames(const CheckpointReader& r, const std::string& prefix, SuccessClassifier<Net>& c) {
  c.positives().set_contents(r.get<Matrix>(prefix + "/positives"), r.get_int(prefix + "/positives_next"));
  c.negatives().set_contents(r.get<Matrix>(prefix + "/negatives"), r.get_int(prefix + "/negatives_next"));
  c.set_updates(r.get_int(prefix + "/updates"));
}

}  // namespace lirf
