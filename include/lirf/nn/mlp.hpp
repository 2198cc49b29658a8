#pragma once
// Mlp<In, Sizes...>: a fully connected network with compile-time layer sizes, ReLU between
// layers and a linear output (the paper: 3 hidden layers of 128). Parameters live in one flat
// vector, [W_0 | b_0 | W_1 | b_1 | ...] with column-major W_l of shape dims[l+1] x dims[l];
// fixed-size Eigen maps over it give the products their sizes at compile time.
#include <array>
#include <type_traits>

#include "lirf/core/error.hpp"
#include "lirf/nn/gemm.hpp"
#include "lirf/nn/init.hpp"
#include "lirf/nn/network.hpp"

namespace lirf {

namespace mlp_detail {
// Eigen instantiates its matrix-product glue once per pair of operand types, and Mlp's
// fixed-size maps make every layer shape a type of its own: a translation unit holding a few
// networks paid for that glue many times over. Where Eigen picks its GEMM at compile time
// anyway, and the fixed sizes already rule out its small-product coefficient path (taken when
// depth + rows + cols < EIGEN_GEMM_TO_COEFFBASED_THRESHOLD), a layer's product runs on
// dynamic-size maps of the same memory instead: the same kernel, with blocking and the GEMV
// fallback chosen from the same run-time sizes, so the same numbers, and the glue is
// instantiated once. The helpers are templates only so that a translation unit that never
// needs them does not instantiate Eigen's glue for them either.
using DynMap = Eigen::Map<Matrix>;
using ConstDynMap = Eigen::Map<const Matrix>;

template <class Lhs, class Rhs, int FixedDims>
inline constexpr bool shared_gemm = Eigen::internal::product_type<Lhs, Rhs>::value == Eigen::GemmProduct &&
                                    FixedDims + 1 >= EIGEN_GEMM_TO_COEFFBASED_THRESHOLD;

// dst = l r
template <int = 0>
void assign_product(DynMap dst, const ConstDynMap& l, const ConstDynMap& r) { dst.noalias() = l * r; }
// dst = l^T r
template <int = 0>
void assign_tproduct(DynMap dst, const ConstDynMap& l, const ConstDynMap& r) {
  dst.noalias() = l.transpose() * r;
}
// dst += l r^T
template <int = 0>
void add_product_t(DynMap dst, const ConstDynMap& l, const ConstDynMap& r) {
  dst.noalias() += l * r.transpose();
}
// Runs the two halves of a layer's backward work one after the other. A caller with a second
// thread (Sac's lanes) passes a runner that does them side by side instead.
struct InTurn {
  template <class F0, class F1> void operator()(F0&& f0, F1&& f1) const {
    f0();
    f1();
  }
};
}  // namespace mlp_detail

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
    std::array<Matrix, num_layers> wt;     // scratch for transposed weights
    Matrix in, dy, dx;                     // scratch for backward_columns
  };

  Mlp() : params_(Vector::Zero(num_params)) {}
  explicit Mlp(Rng& rng) : Mlp() { init(rng); }

  void init(Rng& rng) {
    init_layers<0>(rng);
  }

  // The flat parameter vector: read-only, or writable in place but never resizable (it is
  // always num_params long; see ParamsView). set_params() replaces it whole, checking the size.
  const Vector& params() const { return params_; }
  ParamsView params() { return ParamsView(params_.data(), num_params); }
  void set_params(const Eigen::Ref<const Vector>& p) {
    if (p.size() != num_params)
      throw Error("Mlp::set_params", "parameter vector size differs from num_params " + to_text(num_params), to_text(p.size()));
    params_ = p;
  }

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
    backward(x, c, dy, grad, dx, mlp_detail::InTurn{});
  }
  // The same, with each layer's products split by output rows into two halves that `halves(f0,
  // f1)` may run side by side (they write disjoint rows). Every sum is taken in the same order
  // as above, so the numbers do not depend on how the halves are run.
  template <class Halves>
  void backward(const Matrix& x, Cache& c, const Matrix& dy, Vector* grad, Matrix* dx, const Halves& halves) const {
    if (grad != nullptr && grad->size() != num_params)
      throw Error("Mlp::backward", "gradient vector size differs from num_params " + to_text(num_params), to_text(grad->size()));
    backward_with(params_.data(), x, c, dy, grad != nullptr ? grad->data() : nullptr, dx, halves);
  }

  // The same on parameters held elsewhere (composite networks such as DeepSets keep several
  // Mlps in one flat vector). `grad`, if not null, points at num_params accumulators.
  static const Matrix& forward_with(const Scalar* params, const Matrix& x, Cache& c) {
    require_rows(x, "Mlp::forward");
    forward_layer<0>(params, x, c);
    return c.out[num_layers - 1];
  }
  // DxRows < In: *dx receives only the gradient of the last DxRows inputs (e.g. the action
  // part of a critic's input), which skips the rest of the first layer's transposed product.
  template <int DxRows = In, class Halves = mlp_detail::InTurn>
    requires(DxRows > 0 && DxRows <= In)
  static void backward_with(const Scalar* params, const Matrix& x, Cache& c, const Matrix& dy,
                            Scalar* grad, Matrix* dx, const Halves& halves = {}) {
    require_rows(x, "Mlp::backward");
    if (dy.rows() != out_dim || dy.cols() != x.cols() || c.out[num_layers - 1].cols() != x.cols())
      throw Error("Mlp::backward", "dy must be out_dim x batch of the last forward", to_text(dy.rows()) + "x" + to_text(dy.cols()));
    if (dx != nullptr) dx->resize(DxRows, x.cols());
    backward_layer<num_layers - 1, DxRows>(params, x.data(), x.cols(), c, dy.data(), grad,
                                           dx != nullptr ? dx->data() : nullptr, halves);
  }

  // Backward for just the samples cols[0..n) (each < x.cols()) of the last forward (x, c), as if
  // dy were zero for the others, without parameter gradients: column cols[i] of dx (DxRows x
  // x.cols(), other columns untouched) gets dL/d(last DxRows inputs) of that sample. SAC routes
  // each sample's dQ/da through the one critic that gave the min this way. `work` holds the
  // gathered batch; its buffers keep the full batch's size, so nothing is reallocated.
  template <int DxRows>
    requires(DxRows > 0 && DxRows <= In)
  void backward_columns(const Matrix& x, const Cache& c, const Matrix& dy, const int* cols, Eigen::Index n,
                        Cache& work, Matrix& dx) const {
    const Eigen::Index b = x.cols();
    require_rows(x, "Mlp::backward_columns");
    if (dy.rows() != out_dim || dy.cols() != b || c.out[num_layers - 1].cols() != b || dx.rows() != DxRows || dx.cols() != b)
      throw Error("Mlp::backward_columns", "dy and dx must be sized for the batch of the last forward", to_text(b));
    if (n < 0 || n > b)
      throw Error("Mlp::backward_columns", "column count outside the batch of " + to_text(b), to_text(n));
    for (Eigen::Index i = 0; i < n; ++i)  // n compares, beside the gather and backward of n columns below
      if (cols[i] < 0 || cols[i] >= b)
        throw Error("Mlp::backward_columns", "column index outside the batch of " + to_text(b), to_text(cols[i]));
    gather_cols<In>(x, cols, n, b, work.in);
    gather_cols<out_dim>(dy, cols, n, b, work.dy);
    gather_layers<0>(c, cols, n, b, work);
    reserve(work.dx, DxRows, b);
    backward_layer<num_layers - 1, DxRows>(params_.data(), work.in.data(), n, work, work.dy.data(), nullptr, work.dx.data(),
                                           mlp_detail::InTurn{});
    for (Eigen::Index i = 0; i < n; ++i)
      Eigen::Map<Vec<DxRows>>(dx.data() + Eigen::Index(cols[i]) * DxRows) =
          Eigen::Map<const Vec<DxRows>>(work.dx.data() + i * DxRows);
  }

 private:
  // The input is read as In x x.cols() floats: any other row count would be read past its end.
  static void require_rows(const Matrix& x, const char* where) {
    if (x.rows() != In) throw Error(where, "input rows differ from in_dim " + to_text(In), to_text(x.rows()));
  }

  template <int l> void init_layers(Rng& rng) {
    init_uniform_fan_in(Eigen::Map<Mat<dims[l + 1], dims[l]>>(params_.data() + weight_offset(l)), dims[l], rng);
    init_uniform_fan_in(Eigen::Map<Vec<dims[l + 1]>>(params_.data() + bias_offset(l)), dims[l], rng);
    if constexpr (l + 1 < num_layers) init_layers<l + 1>(rng);
  }

  template <int l> static void forward_layer(const Scalar* p, const Matrix& x, Cache& c) {
    constexpr int rows = dims[l + 1], depth = dims[l];
    constexpr bool hidden = l + 1 < num_layers;
    const Matrix& a = input_of<l>(x, c);
    Matrix& z = c.out[l];
    z.resize(rows, x.cols());
    if constexpr (gemm::enabled && rows % gemm::width == 0) {
      gemm::product<rows>(p + weight_offset(l), rows, depth, a.data(), 1, depth, x.cols(),
                          gemm::BiasOut<hidden>{z.data(), rows, p + bias_offset(l)});
    } else if constexpr (gemm::enabled && rows <= 4 && depth % gemm::width == 0) {
      gemm::narrow_product<rows, depth>(transposed<l>(p, c), a.data(), x.cols(), z.data(), p + bias_offset(l));
      if constexpr (hidden) z = z.cwiseMax(Scalar(0));
    } else {
      // A thin input (e.g. a 3-D observation) gains nothing from GEMM blocking and packing.
      using W = decltype(weight_at<l>(p));
      if constexpr (depth <= 8) z.noalias() = weight_at<l>(p).lazyProduct(a);
      else if constexpr (mlp_detail::shared_gemm<W, Matrix, rows + depth>)
        mlp_detail::assign_product({z.data(), rows, x.cols()}, {p + weight_offset(l), rows, depth},
                                   {a.data(), depth, x.cols()});
      else z.noalias() = weight_at<l>(p) * a;
      z.colwise() += bias_at<l>(p);
      if constexpr (hidden) z = z.cwiseMax(Scalar(0));
    }
    if constexpr (hidden) forward_layer<l + 1>(p, x, c);
  }

  // g = dL/dz_l (rows x b), the gradient at the pre-activation of layer l; x is In x b. Raw
  // pointers so that a gathered sub-batch can use the front of larger buffers.
  template <int l, int DxRows, class Halves>
  static void backward_layer(const Scalar* p, const Scalar* x, Eigen::Index b, Cache& c, const Scalar* g,
                             Scalar* grad, Scalar* dx, const Halves& halves) {
    constexpr int rows = dims[l + 1], depth = dims[l];
    const Scalar* a = l == 0 ? x : c.out[l > 0 ? l - 1 : 0].data();
    // Split into two halves of rows: the weight gradient (with the bias gradient) when the
    // layer's rows halve into whole packets, the backpropagated gradient when its depth does.
    constexpr bool split_grad = gemm::enabled && rows % (2 * gemm::width) == 0;
    constexpr bool split_delta = l > 0 && gemm::enabled && depth % (2 * gemm::width) == 0;
    if constexpr (!std::is_same_v<Halves, mlp_detail::InTurn> && (split_grad || split_delta)) {
      // An unsplit weight gradient first: a narrow layer's uses c.wt[l] as scratch, which
      // transposed<l> fills next.
      if constexpr (!split_grad)
        if (grad != nullptr) layer_gradient<l>(a, b, g, grad, c);
      Scalar* d = nullptr;
      const Scalar* wt = nullptr;
      if constexpr (split_delta) {
        reserve(c.delta[l - 1], depth, b);
        d = c.delta[l - 1].data();
        wt = transposed<l>(p, c);
      }
      // Half h of the rows: [h * rows / 2, (h + 1) * rows / 2) of dW and db, the same of depth
      // for the gated gradient.
      auto half = [&](int h) {
        if constexpr (split_grad) {
          if (grad != nullptr) {
            constexpr int r2 = rows / 2;
            const Eigen::Index r0 = Eigen::Index(h) * r2;
            gemm::product<r2>(g + r0, rows, b, a, depth, 1, depth, gemm::PlainOut<true>{grad + weight_offset(l) + r0, rows});
            Eigen::Map<Vec<r2>> db(grad + bias_offset(l) + r0);
            for (Eigen::Index j = 0; j < b; ++j) db += Eigen::Map<const Vec<r2>>(g + j * rows + r0);
          }
        }
        if constexpr (split_delta) {
          constexpr int d2 = depth / 2;
          const Eigen::Index d0 = Eigen::Index(h) * d2;
          gemm::product<d2>(wt + d0, depth, rows, g, 1, rows, b, gemm::ReluGateOut{d + d0, depth, a + d0});
        }
      };
      halves([&] { half(0); }, [&] { half(1); });
      if constexpr (l > 0) {
        if constexpr (split_delta) backward_layer<l - 1, DxRows>(p, x, b, c, d, grad, dx, halves);
        else backward_layer<l - 1, DxRows>(p, x, b, c, backprop<l>(p, a, b, c, g), grad, dx, halves);
      } else if (dx != nullptr) {
        input_gradient<DxRows>(p, b, c, g, dx);
      }
      return;
    }
    if (grad != nullptr) layer_gradient<l>(a, b, g, grad, c);
    if constexpr (l > 0) {
      backward_layer<l - 1, DxRows>(p, x, b, c, backprop<l>(p, a, b, c, g), grad, dx, halves);
    } else if (dx != nullptr) {
      input_gradient<DxRows>(p, b, c, g, dx);
    }
  }

  // dW_l += g a^T and db_l += g 1 (accumulated into grad).
  template <int l>
  static void layer_gradient(const Scalar* a, Eigen::Index b, const Scalar* g, Scalar* grad, Cache& c) {
    constexpr int rows = dims[l + 1], depth = dims[l];
    const Eigen::Map<const Batch<depth>> am(a, depth, b);
    const Eigen::Map<const Batch<rows>> gm(g, rows, b);
    {
      Eigen::Map<Mat<rows, depth>> dw(grad + weight_offset(l));
      if constexpr (gemm::enabled && rows % gemm::width == 0) {
        gemm::product<rows>(g, rows, b, a, depth, 1, depth, gemm::PlainOut<true>{dw.data(), rows});
      } else if constexpr (gemm::enabled && rows <= 4 && depth % gemm::width == 0) {
        // A narrow layer: dW^T = a g^T has the long side as rows.
        if constexpr (rows == 1) {
          gemm::product<depth>(a, depth, b, g, 1, 1, 1, gemm::PlainOut<true>{dw.data(), depth});
        } else {
          Matrix& t = c.wt[l];  // free until the transposed weights below
          t.resize(depth, rows);
          gemm::product<depth>(a, depth, b, g, rows, 1, rows, gemm::PlainOut<false>{t.data(), depth});
          dw += t.transpose();
        }
      }
      // A narrow layer (e.g. the critic's 1-unit output) is a matrix-vector product when
      // written transposed; Eigen's GEMM path is slow for it (see benchmarks/README.md,
      // 'Measured here').
      else if constexpr (rows <= 4) dw.transpose().noalias() += am * gm.transpose();
      else if constexpr (mlp_detail::shared_gemm<decltype(gm), decltype(am.transpose()), rows + depth>)
        mlp_detail::add_product_t({dw.data(), rows, depth}, {g, rows, b}, {a, depth, b});
      else dw.noalias() += gm * am.transpose();
      Eigen::Map<Vec<rows>> db(grad + bias_offset(l));
      for (Eigen::Index j = 0; j < b; ++j) db += Eigen::Map<const Vec<rows>>(g + j * rows);
    }
  }

  // The gradient at layer l - 1's pre-activation, (W_l^T g) gated by ReLU'(a), into c.delta[l - 1].
  template <int l>
  static const Scalar* backprop(const Scalar* p, const Scalar* a, Eigen::Index b, Cache& c, const Scalar* g) {
    constexpr int rows = dims[l + 1], depth = dims[l];
    const Eigen::Map<const Batch<rows>> gm(g, rows, b);
    {
      reserve(c.delta[l - 1], depth, b);
      Scalar* d = c.delta[l - 1].data();
      if constexpr (gemm::enabled && depth % gemm::width == 0) {
        gemm::product<depth>(transposed<l>(p, c), depth, rows, g, 1, rows, b, gemm::ReluGateOut{d, depth, a});
      } else {
        using Wt = decltype(weight_at<l>(p).transpose());
        if constexpr (mlp_detail::shared_gemm<Wt, decltype(gm), rows + depth>)
          mlp_detail::assign_tproduct({d, depth, b}, {p + weight_offset(l), rows, depth}, {g, rows, b});
        else
          Eigen::Map<Batch<depth>>(d, depth, b).noalias() = weight_at<l>(p).transpose() * gm;
        relu_gate(a, d, depth * b);
      }
      return d;
    }
  }

  // dx = the last DxRows rows of W_0^T g: the gradient of the network's last DxRows inputs.
  template <int DxRows>
  static void input_gradient(const Scalar* p, Eigen::Index b, Cache& c, const Scalar* g, Scalar* dx) {
    constexpr int rows = dims[1];
    const Eigen::Map<const Batch<rows>> gm(g, rows, b);
    {
      // The last DxRows columns of W_0 (contiguous, column-major).
      const Scalar* w = p + weight_offset(0) + Eigen::Index(In - DxRows) * rows;
      if constexpr (gemm::enabled && DxRows % gemm::width == 0) {
        const Scalar* wt = w;
        if constexpr (rows > 1 && DxRows > 1) {
          c.wt[0].resize(DxRows, rows);
          gemm::transpose<rows, DxRows>(w, c.wt[0].data());
          wt = c.wt[0].data();
        }
        gemm::product<DxRows>(wt, DxRows, rows, g, 1, rows, b, gemm::PlainOut<false>{dx, DxRows});
      } else {
        const Eigen::Map<const Mat<rows, DxRows>> wm(w);
        if constexpr (mlp_detail::shared_gemm<decltype(wm.transpose()), decltype(gm), rows + DxRows>)
          mlp_detail::assign_tproduct({dx, DxRows, b}, {w, rows, DxRows}, {g, rows, b});
        else
          Eigen::Map<Batch<DxRows>>(dx, DxRows, b).noalias() = wm.transpose() * gm;
      }
    }
  }

  // Scratch of at least rows x cols; it keeps a larger size, so the front columns serve.
  static void reserve(Matrix& m, Eigen::Index rows, Eigen::Index cols) {
    if (m.rows() != rows || m.cols() < cols) m.resize(rows, cols);
  }

  // W_l^T, column-major, for the products above (W_l itself when it is a single row or column).
  template <int l> static const Scalar* transposed(const Scalar* p, Cache& c) {
    if constexpr (dims[l + 1] == 1 || dims[l] == 1) return p + weight_offset(l);
    else {
      Matrix& wt = c.wt[l];
      wt.resize(dims[l], dims[l + 1]);
      gemm::transpose<dims[l + 1], dims[l]>(p + weight_offset(l), wt.data());
      return wt.data();
    }
  }

  // d *= (a > 0), the ReLU derivative. A plain loop: Eigen 3.4 does not vectorise a cast
  // comparison, GCC does vectorise this.
  static void relu_gate(const Scalar* __restrict a, Scalar* __restrict d, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i) d[i] = a[i] > Scalar(0) ? d[i] : Scalar(0);
  }

  // Columns cols[0..n) of `from` into the front of `to` (kept at least rows x capacity).
  template <int rows>
  static void gather_cols(const Matrix& from, const int* cols, Eigen::Index n, Eigen::Index capacity, Matrix& to) {
    reserve(to, rows, capacity);
    for (Eigen::Index i = 0; i < n; ++i)
      Eigen::Map<Vec<rows>>(to.data() + i * rows) = Eigen::Map<const Vec<rows>>(from.data() + Eigen::Index(cols[i]) * rows);
  }
  template <int l>
  static void gather_layers(const Cache& from, const int* cols, Eigen::Index n, Eigen::Index capacity, Cache& to) {
    gather_cols<dims[l + 1]>(from.out[l], cols, n, capacity, to.out[l]);
    reserve(to.delta[l], dims[l + 1], capacity);
    if constexpr (l + 1 < num_layers) gather_layers<l + 1>(from, cols, n, capacity, to);
  }

  template <int l> static const Matrix& input_of(const Matrix& x, const Cache& c) {
    if constexpr (l == 0) return x;
    else return c.out[l - 1];
  }

  Vector params_;
};

// Polyak averaging of target parameters: target <- (1 - tau) target + tau online. Takes a
// network's params() or any Vector.
inline void polyak_update(Eigen::Ref<Vector> target, const Eigen::Ref<const Vector>& online, Scalar tau) {
  if (target.size() != online.size())
    throw Error("polyak_update", "online parameter count differs from the target's " + to_text(target.size()),
                to_text(online.size()));
  target = (1 - tau) * target + tau * online;
}

}  // namespace lirf
