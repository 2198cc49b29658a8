#pragma once
// DeepSets<ElemDim, NumElems, Extra, Phi, Rho> (Zaheer et al. 2017), the permutation-invariant
// network the paper uses for the weighted blocks: each element x_i goes through phi, ReLU,
// the results are averaged over elements (AvgPool1d along the object axis), concatenated with
// `Extra` non-set inputs (e.g. the critic's action) and passed through rho:
//   f([x_1..x_N], e) = rho([mean_i relu(phi(x_i)); e])
// Input layout per sample: N contiguous elements of ElemDim, then Extra values. Phi and Rho are
// Mlps whose parameters live in this network's one flat vector, [phi | rho].
#include "lirf/core/error.hpp"
#include "lirf/nn/mlp.hpp"

namespace lirf {

template <int ElemDim, int NumElems, int Extra, class Phi, class Rho>
  requires(ElemDim > 0 && NumElems > 0 && Extra >= 0 && Phi::in_dim == ElemDim &&
           Rho::in_dim == Phi::out_dim + Extra)
class DeepSets {
 public:
  static constexpr int set_dim = ElemDim * NumElems;
  static constexpr int in_dim = set_dim + Extra;
  static constexpr int out_dim = Rho::out_dim;
  static constexpr int pooled_dim = Phi::out_dim;
  static constexpr Eigen::Index num_params = Phi::num_params + Rho::num_params;

  struct Cache {
    Matrix elems;       // ElemDim x (N B): every element of every sample, one per column
    Matrix phi_out;     // relu(phi(elems))
    Matrix rho_in;      // [pooled; extra]
    Matrix d_rho_in, d_phi_out, d_elems;
    typename Phi::Cache phi;
    typename Rho::Cache rho;
  };

  DeepSets() : params_(Vector::Zero(num_params)) {}
  explicit DeepSets(Rng& rng) : DeepSets() { init(rng); }

  void init(Rng& rng) {
    Phi phi(rng);
    Rho rho(rng);
    params_ << phi.params(), rho.params();
  }

  // As Mlp's: read-only, or writable in place at its fixed length; set_params checks the size.
  const Vector& params() const { return params_; }
  ParamsView params() { return ParamsView(params_.data(), num_params); }
  void set_params(const Eigen::Ref<const Vector>& p) {
    if (p.size() != num_params)
      throw Error("DeepSets::set_params", "parameter vector size differs from num_params " + to_text(num_params),
                  to_text(p.size()));
    params_ = p;
  }

  const Matrix& forward(const Matrix& x, Cache& c) const {
    if (x.rows() != in_dim)
      throw Error("DeepSets::forward", "input rows differ from in_dim " + to_text(in_dim), to_text(x.rows()));
    const Eigen::Index b = x.cols();
    // Column-major: sample j's elements are contiguous, so the set part reshapes for free.
    c.elems.resize(ElemDim, NumElems * b);
    for (Eigen::Index j = 0; j < b; ++j)
      c.elems.middleCols(j * NumElems, NumElems) =
          Eigen::Map<const Mat<ElemDim, NumElems>>(x.col(j).data());
    c.phi_out = Phi::forward_with(params_.data(), c.elems, c.phi).cwiseMax(Scalar(0));
    c.rho_in.resize(Rho::in_dim, b);
    const Scalar inv_n = Scalar(1) / NumElems;
    for (Eigen::Index j = 0; j < b; ++j)
      c.rho_in.col(j).template head<pooled_dim>() =
          c.phi_out.middleCols(j * NumElems, NumElems).rowwise().sum() * inv_n;
    if constexpr (Extra > 0) c.rho_in.bottomRows(Extra) = x.bottomRows(Extra);
    return Rho::forward_with(params_.data() + Phi::num_params, c.rho_in, c.rho);
  }

  void backward(const Matrix& x, Cache& c, const Matrix& dy, Vector* grad, Matrix* dx) const {
    if (grad != nullptr && grad->size() != num_params)
      throw Error("DeepSets::backward", "gradient vector size differs from num_params " + to_text(num_params), to_text(grad->size()));
    if (x.rows() != in_dim)
      throw Error("DeepSets::backward", "input rows differ from in_dim " + to_text(in_dim), to_text(x.rows()));
    // The batch is the last forward's (the caches are sized for it), whatever x says.
    if (x.cols() != c.rho_in.cols())
      throw Error("DeepSets::backward", "input columns differ from the last forward's batch of " + to_text(c.rho_in.cols()),
                  to_text(x.cols()));
    const Eigen::Index b = x.cols();
    Scalar* g = grad != nullptr ? grad->data() : nullptr;
    Rho::backward_with(params_.data() + Phi::num_params, c.rho_in, c.rho, dy,
                       g != nullptr ? g + Phi::num_params : nullptr, &c.d_rho_in);
    // The mean hands each element 1/N of the pooled gradient; ReLU gates it.
    c.d_phi_out.resize(pooled_dim, NumElems * b);
    const Scalar inv_n = Scalar(1) / NumElems;
    for (Eigen::Index j = 0; j < b; ++j)
      c.d_phi_out.middleCols(j * NumElems, NumElems) =
          (c.d_rho_in.col(j).template head<pooled_dim>() * inv_n).replicate(1, NumElems);
    c.d_phi_out.array() *= (c.phi_out.array() > Scalar(0)).template cast<Scalar>();
    Phi::backward_with(params_.data(), c.elems, c.phi, c.d_phi_out, g, dx != nullptr ? &c.d_elems : nullptr);
    if (dx != nullptr) {
      dx->resize(in_dim, b);
      for (Eigen::Index j = 0; j < b; ++j)
        Eigen::Map<Mat<ElemDim, NumElems>>(dx->col(j).data()) = c.d_elems.middleCols(j * NumElems, NumElems);
      if constexpr (Extra > 0) dx->bottomRows(Extra) = c.d_rho_in.bottomRows(Extra);
    }
  }

 private:
  Vector params_;
};

}  // namespace lirf
