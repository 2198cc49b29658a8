#pragma once
// The contract between networks (Mlp, DeepSets) and the learners that train them (SAC, the
// classifiers). A network keeps all its parameters in one flat vector so that optimisers,
// Polyak averaging and checkpoints treat every network alike; a batch is one sample per column.
#include <concepts>

#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

template <class N>
concept Network = requires(N& n, const N& cn, Rng& rng, typename N::Cache& cache, const Matrix& x,
                           Vector* grad, Matrix* dx) {
  { N::in_dim } -> std::convertible_to<int>;
  { N::out_dim } -> std::convertible_to<int>;
  { N::num_params } -> std::convertible_to<Eigen::Index>;
  { cn.params() } -> std::same_as<const Vector&>;
  { n.params() } -> std::same_as<Vector&>;
  n.init(rng);
  // forward(x, cache) -> out_dim x B outputs (a reference into the cache).
  { cn.forward(x, cache) } -> std::same_as<const Matrix&>;
  // backward(x, cache, dy, grad, dx): accumulates dL/dparams into *grad (if non-null) and
  // writes dL/dx into *dx (if non-null), given dy = dL/doutput for the batch forwarded last.
  cn.backward(x, cache, x, grad, dx);
};

}  // namespace lirf
