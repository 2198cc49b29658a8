#pragma once
// The contract between networks (Mlp, DeepSets) and the learners that train them (SAC, the
// classifiers). A network keeps all its parameters in one flat vector so that optimisers,
// Polyak averaging and checkpoints treat every network alike; a batch is one sample per column.
#include <cmath>
#include <concepts>
#include <string>

#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

// A network's parameters as its non-const params() hands them out: the flat vector itself,
// writable in place (optimisers, Polyak averaging, checkpoints fill it) but of fixed length, so
// nothing outside the network can resize what forward() reads as num_params values. (Eigen's
// size preconditions still hold: assign a whole vector of a run-time size through set_params,
// which checks it.)
using ParamsView = Eigen::Map<Vector>;

template <class N>
concept Network = requires(N& n, const N& cn, Rng& rng, typename N::Cache& cache, const Matrix& x,
                           const Vector& p, Vector* grad, Matrix* dx) {
  { N::in_dim } -> std::convertible_to<int>;
  { N::out_dim } -> std::convertible_to<int>;
  { N::num_params } -> std::convertible_to<Eigen::Index>;
  { cn.params() } -> std::same_as<const Vector&>;
  { n.params() } -> std::same_as<ParamsView>;
  // set_params(p): all parameters at once; lirf::Error unless p has num_params values.
  n.set_params(p);
  n.init(rng);
  // forward(x, cache) -> out_dim x B outputs (a reference into the cache); lirf::Error unless x
  // has in_dim rows.
  { cn.forward(x, cache) } -> std::same_as<const Matrix&>;
  // backward(x, cache, dy, grad, dx): accumulates dL/dparams into *grad (if non-null) and
  // writes dL/dx into *dx (if non-null), given dy = dL/doutput for the batch forwarded last;
  // lirf::Error unless x, dy and *grad have the shapes of that batch and of the network.
  cn.backward(x, cache, x, grad, dx);
};

// Throws lirf::Error(where, what, "<value> at index i") (or "at row i, column j" for a matrix)
// at the first coefficient of `m` for which ok(value) is false. For checking what a checkpoint
// or a caller hands over before it is used: network parameters, optimiser moments, states.
template <class D, class Ok>
void require_each(const Eigen::DenseBase<D>& m, Ok&& ok, const std::string& where, const std::string& what) {
  for (Eigen::Index j = 0; m.size() != 0 && j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const auto v = m.coeff(i, j);
      if (ok(v)) continue;
      const std::string at = m.cols() == 1 ? "index " + std::to_string(i)
                             : m.rows() == 1 ? "index " + std::to_string(j)
                                             : "row " + std::to_string(i) + ", column " + std::to_string(j);
      throw Error(where, what, to_text(v) + " at " + at);
    }
}

// lirf::Error(where, "<name> must be finite", "<value> at index i") at the first NaN or
// infinity, e.g. require_finite(r.get<Vector>("sac/actor"), "LirfPipeline::load", "sac/actor").
template <class D>
void require_finite(const Eigen::DenseBase<D>& m, const std::string& where, const std::string& name) {
  require_each(m, [](auto v) { return std::isfinite(v); }, where, name + " must be finite");
}

}  // namespace lirf
