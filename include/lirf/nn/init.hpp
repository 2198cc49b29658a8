#pragma once
// Parameter initialisation. The default matches PyTorch's nn.Linear (and therefore SB3 and the
// paper's implementation): weights and biases uniform in +-1/sqrt(fan_in).
#include <cmath>

#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

template <class Block>
void init_uniform_fan_in(Block&& block, int fan_in, Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
  for (Eigen::Index j = 0; j < block.cols(); ++j)
    for (Eigen::Index i = 0; i < block.rows(); ++i)
      block(i, j) = static_cast<Scalar>(rng.uniform(-bound, bound));
}

}  // namespace lirf
