#pragma once
// Mlp<In, Sizes...>: a fully connected network with compile-time layer sizes, ReLU between
// layers and a linear output (the paper: 3 hidden layers of 128). Parameters live in one flat
// vector, [W_0 | b_0 | W_1 | b_1 | ...] with column-major W_l of shape dims[l+1] x dims[l];
// fixed-size Eigen maps over it give the products their sizes at compile time.
#include <array>

#include "lirf/core/error.hpp"
#include "lirf/nn/init.hpp"
#include "lirf/nn/network.hpp"

namespace lirf {

template <int In, int... Sizes>
  requires(sizeof...(Sizes) >= 1 && In > 0 && ((Sizes > 0) && ...))
class Mlp {
 public:
  static constexpr int num_layers = sizeof...(Sizes);
  static constexpr std::array<int, num_layers + 1> dims{In, Sizes...};
  static constexpr int in_dim = In;
  static constexpr int out_dim = dims[num_layers];

  static constexpr Eigen::Index weight_offset(int l) {
    Eigen::Index off = 0;
    for (int k = 0; k < l; ++k) off += Eigen::Index(dims[k + 1]) * (dims[k] + 1);
    return off;
  }
  static constexpr Eigen::Index bias_offset(int l) {
    return weight_offset(l) + Eigen::Index(dims[l + 1]) * dims[l];
  }
  static constexpr Eigen::Index num_params = weight_offset(num_layers);

  // Activations of the last forward pass (needed by backward) and backward scratch. Sized on
  // first use for a batch size and reused after, so steady-state training does not allocate.
  struct Cache {
    std::array<Matrix, num_layers> out;    // layer outputs (after ReLU for hidden layers)
    std::array<Matrix, num_layers> delta;  // dL/d(hidden output), scratch for backward
  };

  Mlp() : params_(Vector::Zero(num_params)) {}
  explicit Mlp(Rng& rng) : Mlp() { init(rng); }

  void init(Rng& rng) {
    init_layers<0>(rng);
  }

  const Vector& params() const { return params_; }
  Vector& params() { return params_; }

  template <int l> auto weight() const { return weight_at<l>(params_.data()); }
  template <int l> auto bias() const { return bias_at<l>(params_.data()); }
  template <int l> static auto weight_at(const Scalar* p) {
    return Eigen::Map<const Mat<dims[l + 1], dims[l]>>(p + weight_offset(l));
  }
  template <int l> static auto bias_at(const Scalar* p) {
    return Eigen::Map<const Vec<dims[l + 1]>>(p + bias_offset(l));
  }

  const Matrix& forward(const Matrix& x, Cache& c) const { return forward_with(params_.data(), x, c); }

  void backward(const Matrix& x, Cache& c, const Matrix& dy, Vector* grad, Matrix* dx) const {
    if (grad != nullptr && grad->size() != num_params)
      throw Error("Mlp::backward", "gradient vector size differs from num_params " + to_text(num_params), to_text(grad->size()));
    backward_with(params_.data(), x, c, dy, grad != nullptr ? grad->data() : nullptr, dx);
  }

  // The same on parameters held elsewhere (composite networks such as DeepSets keep several
  // Mlps in one flat vector). `grad`, if not null, points at num_params accumulators.
  static const Matrix& forward_with(const Scalar* params, const Matrix& x, Cache& c) {
    if (x.rows() != In) throw Error("Mlp::forward", "input rows differ from in_dim " + to_text(In), to_text(x.rows()));
    forward_layer<0>(params, x, c);
    return c.out[num_layers - 1];
  }
  static void backward_with(const Scalar* params, const Matrix& x, Cache& c, const Matrix& dy,
                            Scalar* grad, Matrix* dx) {
    if (dy.rows() != out_dim || dy.cols() != x.cols() || c.out[num_layers - 1].cols() != x.cols())
      throw Error("Mlp::backward", "dy must be out_dim x batch of the last forward", to_text(dy.rows()) + "x" + to_text(dy.cols()));
    backward_layer<num_layers - 1>(params, x, c, dy, grad, dx);
  }

 private:
  template <int l> void init_layers(Rng& rng) {
    init_uniform_fan_in(Eigen::Map<Mat<dims[l + 1], dims[l]>>(params_.data() + weight_offset(l)), dims[l], rng);
    init_uniform_fan_in(Eigen::Map<Vec<dims[l + 1]>>(params_.data() + bias_offset(l)), dims[l], rng);
    if constexpr (l + 1 < num_layers) init_layers<l + 1>(rng);
  }

  template <int l> static void forward_layer(const Scalar* p, const Matrix& x, Cache& c) {
    const Matrix& a = input_of<l>(x, c);
    Matrix& z = c.out[l];
    z.resize(dims[l + 1], x.cols());
    // A thin input (e.g. a 3-D observation) gains nothing from GEMM blocking and packing.
    if constexpr (dims[l] <= 8) z.noalias() = weight_at<l>(p).lazyProduct(a);
    else z.noalias() = weight_at<l>(p) * a;
    z.colwise() += bias_at<l>(p);
    if constexpr (l + 1 < num_layers) {
      z = z.cwiseMax(Scalar(0));
      forward_layer<l + 1>(p, x, c);
    }
  }

  // g = dL/dz_l, the gradient at the pre-activation of layer l.
  template <int l>
  static void backward_layer(const Scalar* p, const Matrix& x, Cache& c, const Matrix& g, Scalar* grad, Matrix* dx) {
    const Matrix& a = input_of<l>(x, c);
    if (grad != nullptr) {
      Eigen::Map<Mat<dims[l + 1], dims[l]>> dw(grad + weight_offset(l));
      // A narrow layer (e.g. the critic's 1-unit output) is a matrix-vector product when
      // written transposed; Eigen's GEMM path is slow for it.
      if constexpr (dims[l + 1] <= 4) dw.transpose().noalias() += a * g.transpose();
      else dw.noalias() += g * a.transpose();
      Eigen::Map<Vec<dims[l + 1]>>(grad + bias_offset(l)) += g.rowwise().sum();
    }
    if constexpr (l > 0) {
      Matrix& d = c.delta[l - 1];
      d.resize(dims[l], x.cols());
      d.noalias() = weight_at<l>(p).transpose() * g;
      relu_gate(a, d);
      backward_layer<l - 1>(p, x, c, d, grad, dx);
    } else if (dx != nullptr) {
      dx->resize(In, x.cols());
      dx->noalias() = weight_at<0>(p).transpose() * g;
    }
  }

  // d *= (a > 0), the ReLU derivative. A plain loop: Eigen 3.4 does not vectorise a cast
  // comparison, GCC does vectorise this.
  static void relu_gate(const Matrix& a, Matrix& d) {
    const Scalar* __restrict ap = a.data();
    Scalar* __restrict dp = d.data();
    const Eigen::Index n = d.size();
    for (Eigen::Index i = 0; i < n; ++i) dp[i] = ap[i] > Scalar(0) ? dp[i] : Scalar(0);
  }

  template <int l> static const Matrix& input_of(const Matrix& x, const Cache& c) {
    if constexpr (l == 0) return x;
    else return c.out[l - 1];
  }

  Vector params_;
};

// Polyak averaging of target parameters: target <- (1 - tau) target + tau online.
inline void polyak_update(Vector& target, const Vector& online, Scalar tau) {
  target = (1 - tau) * target + tau * online;
}

}  // namespace lirf
