#pragma once
// Scalar and fixed-size vector types shared by every part of lirf.
#include <Eigen/Core>

namespace lirf {

using Scalar = float;
template <int N> using Vec = Eigen::Matrix<Scalar, N, 1>;
template <int R, int C> using Mat = Eigen::Matrix<Scalar, R, C>;
// A batch: one sample per column, features as rows (R fixed, batch size at run time).
template <int R> using Batch = Eigen::Matrix<Scalar, R, Eigen::Dynamic>;
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
// What visit_state() hands a visitor for each learned vector (core/extension.hpp): a network's
// fixed-length params() (nn/network.hpp) or a plain Vector member, in place and not resizable
// either way, so a visitor cannot break the length the owner relies on.
using ParamsRef = Eigen::Ref<Vector>;

// What an environment returns from step(). `terminal` means the episode ended in an absorbing
// state (no bootstrapping); running out of the horizon is not terminal and is decided by the
// training loop.
template <class Observation>
struct Step {
  Observation observation;
  Scalar reward = 0;
  bool terminal = false;
};

template <class V> inline constexpr int dim_v = V::RowsAtCompileTime;

}  // namespace lirf
