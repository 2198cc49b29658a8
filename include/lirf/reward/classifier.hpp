#pragma once
// The single-observation success classifier D(o) = sigmoid(f(o)) of Alg. 1 step 1 (VICE's).
// f is any Network with one output (Mlp 3x128 in the paper, Deep Sets for the blocks). It is
// trained with binary cross-entropy on positive frames (the user's actionable examples P,
// restored and observed) against negative frames (the policy's own), on balanced batches, with
// mixup (lambda ~ Beta(a, a), inputs and labels mixed) and L2 weight decay.
//
// log D and log(1 - D) come from the logit through softplus, so they stay finite where D
// rounds to 0 or 1 in float:  log D = -softplus(-f),  log(1 - D) = -softplus(f).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/memory.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/nn/network.hpp"

namespace lirf {

// softplus(x) = log(1 + e^x), without overflow for large |x|.
inline Scalar softplus(Scalar x) { return std::max(x, Scalar(0)) + std::log1p(std::exp(-std::abs(x))); }
inline Scalar sigmoid(Scalar x) {
  if (x >= 0) return Scalar(1) / (Scalar(1) + std::exp(-x));
  const Scalar e = std::exp(x);
  return e / (Scalar(1) + e);
}
inline Scalar log_sigmoid(Scalar x) { return -softplus(-x); }

// log D(o) and log(1 - D(o)) for any Classifier, from its logit.
template <class C, class O>
  requires Classifier<C, O>
Scalar log_probability(const C& d, const O& o) { return log_sigmoid(static_cast<Scalar>(d.logit(o))); }
template <class C, class O>
  requires Classifier<C, O>
Scalar log_one_minus_probability(const C& d, const O& o) {
  return log_sigmoid(-static_cast<Scalar>(d.logit(o)));
}

// Beta(a, a) variates for mixup. a = 1 (the default) is U(0, 1); other values go through two
// Gamma(a) draws (Marsaglia & Tsang 2000), written here so a seed gives the same numbers on
// every standard library.
inline double sample_gamma(double a, Rng& rng) {
  if (a < 1) return sample_gamma(a + 1, rng) * std::pow(std::max(rng.uniform(), 1e-300), 1.0 / a);
  const double d = a - 1.0 / 3.0, c = 1.0 / std::sqrt(9.0 * d);
  for (;;) {
    const double x = rng.normal();
    double v = 1 + c * x;
    if (v <= 0) continue;
    v = v * v * v;
    const double u = rng.uniform();
    if (u > 0 && std::log(u) < 0.5 * x * x + d - d * v + d * std::log(v)) return d * v;
  }
}
inline double sample_symmetric_beta(double a, Rng& rng) {
  if (a == 1.0) return rng.uniform();
  const double x = sample_gamma(a, rng), y = sample_gamma(a, rng);
  return x / (x + y);
}

struct ClassifierConfig {
  double lr = 3e-4;             // Adam, as every network in the paper
  int batch_size = 256;         // half positives, half negatives (balanced)
  double weight_decay = 1e-4;   // L2 on all parameters: keeps the logit, hence the rewards, tame
  bool mixup = true;            // mixup regularises the decision boundary (VICE-RAQ's choice)
  double mixup_alpha = 1.0;     // lambda ~ Beta(alpha, alpha); 1 = U(0, 1)
  long positive_capacity = 100'000;  // ring buffers of frames; the oldest are overwritten
  long negative_capacity = 200'000;

  // Throws lirf::Error naming the first field out of range, with its value. Sizes are checked
  // for 1-D frames here and for the real ones by validate(frame_dim), which the classifier calls.
  void validate() const { validate(1); }
  // Both frame buffers (capacity x frame_dim floats each) are allocated whole at construction:
  // together they must fit in the machine's physical memory (lirf/core/memory.hpp). batch_size
  // is bounded as SacConfig's, for the same reason (activations per sample).
  void validate(int frame_dim) const {
    const char* w = "ClassifierConfig";
    require(std::isfinite(lr) && lr > 0 && lr < 1, w, "lr must be finite and in (0, 1)", lr);
    require(batch_size >= 2, w, "batch_size must be >= 2 (one positive, one negative)", batch_size);
    if (batch_size > max_batch_size)
      throw Error(w, "batch_size must be at most " + to_text(max_batch_size), to_text(batch_size));
    require(std::isfinite(weight_decay) && weight_decay >= 0, w, "weight_decay must be finite and >= 0",
            weight_decay);
    require(std::isfinite(mixup_alpha) && mixup_alpha > 0, w, "mixup_alpha must be finite and > 0", mixup_alpha);
    require(positive_capacity > 0, w, "positive_capacity must be positive", positive_capacity);
    require(negative_capacity > 0, w, "negative_capacity must be positive", negative_capacity);
    if (frame_dim < 1) throw Error(w, "validate: frame_dim must be positive", to_text(frame_dim));
    const auto frame = std::uint64_t(frame_dim) * sizeof(Scalar);
    const auto pos = static_cast<std::uint64_t>(positive_capacity), neg = static_cast<std::uint64_t>(negative_capacity);
    require_fits_in_memory(pos, frame, w, "positive_capacity");
    require_fits_in_memory(neg, frame, w, "negative_capacity", bytes_of(pos, frame));
  }
  static constexpr int max_batch_size = 1 << 20;

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<ClassifierConfig>() == 7, "ClassifierConfig has another field: add it to visit_fields");
    v("lr", lr);
    v("batch_size", batch_size);
    v("weight_decay", weight_decay);
    v("mixup", mixup);
    v("mixup_alpha", mixup_alpha);
    v("positive_capacity", positive_capacity);
    v("negative_capacity", negative_capacity);
  }
};

struct ClassifierStats {
  std::int64_t updates = 0;
  Scalar loss = 0;  // BCE of the last (mixed) batch
};

// A ring of frames, one per column; all memory is taken at construction.
template <int Dim>
class FrameBuffer {
 public:
  explicit FrameBuffer(Eigen::Index capacity) : data_(Dim, capacity) {}
  void add(const Vec<Dim>& f) {
    data_.col(next_) = f;
    next_ = (next_ + 1) % data_.cols();
    size_ = std::min<Eigen::Index>(size_ + 1, data_.cols());
  }
  auto sample(Rng& rng) const { return data_.col(static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(size_)))); }
  Eigen::Index size() const { return size_; }
  Eigen::Index capacity() const { return data_.cols(); }
  void clear() { size_ = next_ = 0; }
  // The stored frames in storage order; next() is where the ring writes next. For checkpoints.
  Matrix contents() const { return data_.leftCols(size_); }
  Eigen::Index next() const { return next_; }
  void set_contents(const Matrix& m, Eigen::Index next) {
    require(m.rows() == Dim && m.cols() <= data_.cols(), "FrameBuffer::set_contents",
            "frames must be Dim x n with n <= capacity", to_text(m.rows()) + "x" + to_text(m.cols()));
    require(next >= 0 && next < data_.cols() && (m.cols() == data_.cols() || next == m.cols() % data_.cols()),
            "FrameBuffer::set_contents", "write position inconsistent with the stored count", next);
    data_.leftCols(m.cols()) = m;
    size_ = m.cols();
    next_ = next;
  }

 private:
  Matrix data_;
  Eigen::Index size_ = 0, next_ = 0;
};

template <Network Net>
  requires(Net::out_dim == 1 && std::default_initializable<Net>)
class SuccessClassifier {
 public:
  static constexpr int in_dim = Net::in_dim;
  using Observation = Vec<in_dim>;
  using NetworkType = Net;

  SuccessClassifier(const ClassifierConfig& cfg, Rng& rng)
      : cfg_((cfg.validate(in_dim), cfg)), pos_(cfg.positive_capacity), neg_(cfg.negative_capacity) {
    net_.init(rng);
    opt_ = Adam(Net::num_params, {.lr = cfg_.lr, .weight_decay = cfg_.weight_decay});
    grad_ = Vector::Zero(Net::num_params);
    x_.resize(in_dim, cfg_.batch_size);
    y_.resize(1, cfg_.batch_size);
    dy_.resize(1, cfg_.batch_size);
    mix_x_.resize(in_dim, cfg_.batch_size);
    mix_y_.resize(1, cfg_.batch_size);
    one_.resize(in_dim, 1);
  }

  // f(o). Not thread-safe: it reuses one scratch buffer so judging a frame never allocates.
  Scalar logit(const Observation& o) const {
    one_.col(0) = o;
    return net_.forward(one_, one_cache_)(0, 0);
  }
  Scalar probability(const Observation& o) const { return sigmoid(logit(o)); }
  Scalar log_probability(const Observation& o) const { return log_sigmoid(logit(o)); }
  Scalar log_one_minus_probability(const Observation& o) const { return log_sigmoid(-logit(o)); }
  // f for a batch of frames (in_dim x B) into out (1 x B).
  void logits(const Matrix& frames, Matrix& out) const { out = net_.forward(frames, batch_cache_); }

  void add_positive(const Observation& o) { pos_.add(o); }
  void add_negative(const Observation& o) { neg_.add(o); }
  const FrameBuffer<in_dim>& positives() const { return pos_; }
  const FrameBuffer<in_dim>& negatives() const { return neg_; }
  FrameBuffer<in_dim>& positives() { return pos_; }
  FrameBuffer<in_dim>& negatives() { return neg_; }

  // One Adam step of BCE on a balanced, mixed-up batch. Allocation-free after construction.
  const ClassifierStats& train_step(Rng& rng) {
    require(pos_.size() > 0, "SuccessClassifier::train_step", "no positive frames", pos_.size());
    require(neg_.size() > 0, "SuccessClassifier::train_step", "no negative frames", neg_.size());
    const Eigen::Index b = cfg_.batch_size, half = b / 2;
    for (Eigen::Index j = 0; j < b; ++j) {
      const bool positive = j < half;
      x_.col(j) = positive ? pos_.sample(rng) : neg_.sample(rng);
      y_(0, j) = positive ? Scalar(1) : Scalar(0);
    }
    const Matrix* x = &x_;
    const Matrix* y = &y_;
    if (cfg_.mixup) {
      // Each sample is mixed with a random partner from the same batch, lambda per sample.
      for (Eigen::Index j = 0; j < b; ++j) {
        const auto k = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(b)));
        const auto lam = static_cast<Scalar>(sample_symmetric_beta(cfg_.mixup_alpha, rng));
        mix_x_.col(j) = lam * x_.col(j) + (1 - lam) * x_.col(k);
        mix_y_(0, j) = lam * y_(0, j) + (1 - lam) * y_(0, k);
      }
      x = &mix_x_;
      y = &mix_y_;
    }
    const Matrix& f = net_.forward(*x, train_cache_);
    // BCE with soft labels: softplus(f) - y f;  d/df = (sigmoid(f) - y) / B.
    Scalar loss = 0;
    const Scalar inv_b = Scalar(1) / static_cast<Scalar>(b);
    for (Eigen::Index j = 0; j < b; ++j) {
      const Scalar fj = f(0, j), yj = (*y)(0, j);
      loss += (softplus(fj) - yj * fj) * inv_b;
      dy_(0, j) = (sigmoid(fj) - yj) * inv_b;
    }
    if (!std::isfinite(loss))
      throw Error("SuccessClassifier::train_step", "non-finite loss at update " + to_text(stats_.updates + 1),
                  to_text(loss));
    grad_.setZero();
    net_.backward(*x, train_cache_, dy_, &grad_, nullptr);
    opt_.step(net_.params(), grad_);
    ++stats_.updates;
    stats_.loss = loss;
    return stats_;
  }

  const ClassifierConfig& config() const { return cfg_; }
  const ClassifierStats& stats() const { return stats_; }
  const Net& network() const { return net_; }
  Net& network() { return net_; }

  // Every learned number and the optimiser, for checkpoints (same shape as Sac's visitors).
  template <class Visitor> void visit_state(Visitor&& v) { v("net", net_.params()); }
  template <class Visitor> void visit_optimisers(Visitor&& v) { v("net", opt_); }
  void set_updates(std::int64_t n) { stats_.updates = n; }

 private:
  ClassifierConfig cfg_;
  Net net_;
  Adam opt_;
  FrameBuffer<in_dim> pos_, neg_;
  ClassifierStats stats_;
  // Scratch: the training batch, its mixed copy, gradients, and a one-column input for logit().
  Matrix x_, y_, dy_, mix_x_, mix_y_;
  Vector grad_;
  typename Net::Cache train_cache_;
  mutable typename Net::Cache one_cache_, batch_cache_;
  mutable Matrix one_;
};

// The paper's classifier network: three hidden layers of 128 on one frame.
template <int FrameDim> using DefaultClassifierNet = Mlp<FrameDim, 128, 128, 128, 1>;

// Fraction of frames classified correctly at threshold 0.5 (for tests and reports).
template <class C, int Dim>
  requires Classifier<C, Vec<Dim>>
double classifier_accuracy(const C& d, const Batch<Dim>& positives, const Batch<Dim>& negatives) {
  const Eigen::Index n = positives.cols() + negatives.cols();
  require(n > 0, "classifier_accuracy", "no frames to classify", n);
  long right = 0;
  for (Eigen::Index j = 0; j < positives.cols(); ++j) right += d.probability(Vec<Dim>(positives.col(j))) > 0.5f;
  for (Eigen::Index j = 0; j < negatives.cols(); ++j) right += d.probability(Vec<Dim>(negatives.col(j))) <= 0.5f;
  return double(right) / double(n);
}

}  // namespace lirf
