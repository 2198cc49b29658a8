#pragma once
// A fixed-capacity ring of transitions (o, a, r, o', terminal), stored column-wise so a sampled
// batch is a gather of columns. All memory is taken at construction.
#include <cstdint>

#include "lirf/core/error.hpp"
#include "lirf/core/random.hpp"
#include "lirf/core/types.hpp"

namespace lirf {

template <int ObsDim, int ActDim>
struct TransitionBatch {
  Matrix obs, action, reward, next_obs, terminal;  // O x B, A x B, 1 x B, O x B, 1 x B
  void resize(Eigen::Index b) {
    obs.resize(ObsDim, b); action.resize(ActDim, b); reward.resize(1, b);
    next_obs.resize(ObsDim, b); terminal.resize(1, b);
  }
  Eigen::Index size() const { return obs.cols(); }
};

template <int ObsDim, int ActDim>
class ReplayBuffer {
 public:
  explicit ReplayBuffer(Eigen::Index capacity) {
    require(capacity > 0, "ReplayBuffer", "capacity must be positive", capacity);
    obs_.resize(ObsDim, capacity); next_obs_.resize(ObsDim, capacity);
    action_.resize(ActDim, capacity); reward_.resize(1, capacity); terminal_.resize(1, capacity);
  }

  void add(const Vec<ObsDim>& o, const Vec<ActDim>& a, Scalar r, const Vec<ObsDim>& o2, bool terminal) {
    obs_.col(next_) = o; action_.col(next_) = a; reward_(0, next_) = r;
    next_obs_.col(next_) = o2; terminal_(0, next_) = terminal ? Scalar(1) : Scalar(0);
    next_ = (next_ + 1) % capacity();
    if (size_ < capacity()) ++size_;
  }

  // Uniform with replacement, as SB3 samples.
  void sample(Eigen::Index batch, Rng& rng, TransitionBatch<ObsDim, ActDim>& out) const {
    require(size_ > 0, "ReplayBuffer::sample", "buffer is empty", size_);
    out.resize(batch);
    for (Eigen::Index j = 0; j < batch; ++j) {
      const auto i = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(size_)));
      // Fixed-size column copies: the dynamic ones cost more than the copy itself.
      copy_col<ObsDim>(obs_, i, out.obs, j); copy_col<ActDim>(action_, i, out.action, j);
      out.reward(0, j) = reward_(0, i); copy_col<ObsDim>(next_obs_, i, out.next_obs, j);
      out.terminal(0, j) = terminal_(0, i);
    }
  }

  Eigen::Index size() const { return size_; }
  Eigen::Index capacity() const { return obs_.cols(); }
  void clear() { size_ = 0; next_ = 0; }

 private:
  template <int R> static void copy_col(const Matrix& from, Eigen::Index i, Matrix& to, Eigen::Index j) {
    Eigen::Map<Vec<R>>(to.data() + j * R) = Eigen::Map<const Vec<R>>(from.data() + i * R);
  }

  Matrix obs_, next_obs_, action_, reward_, terminal_;
  Eigen::Index size_ = 0, next_ = 0;
};

}  // namespace lirf
