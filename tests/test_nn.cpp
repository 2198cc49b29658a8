#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/io/checkpoint.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/deep_sets.hpp"
#include "lirf/nn/mlp.hpp"
#include "support/error_text.hpp"

namespace {

using Net = lirf::Mlp<3, 8, 8, 2>;

// L = sum(C .* f(x)), evaluated in double.
double loss(const Net& net, const lirf::Matrix& x, const lirf::Matrix& c) {
  Net::Cache cache;
  return (net.forward(x, cache).cast<double>().array() * c.cast<double>().array()).sum();
}

}  // namespace

static_assert(lirf::Network<Net>);
static_assert(Net::num_params == 8 * 3 + 8 + 8 * 8 + 8 + 2 * 8 + 2);

TEST_CASE("Mlp initialisation is uniform within 1 over sqrt fan_in and seeded") {
  lirf::Rng r1(5), r2(5);
  Net a(r1), b(r2);
  CHECK(a.params() == b.params());
  CHECK((a.weight<0>().array().abs() <= 1 / std::sqrt(3.f)).all());
  CHECK((a.weight<1>().array().abs() <= 1 / std::sqrt(8.f)).all());
  CHECK(a.params().cwiseAbs().maxCoeff() > 0.2f);
}

TEST_CASE("Mlp forward is ReLU hidden layers and a linear output") {
  lirf::Rng rng(1);
  Net net(rng);
  lirf::Matrix x = lirf::Matrix::Random(3, 4);
  Net::Cache cache;
  const lirf::Matrix y = net.forward(x, cache);
  const Eigen::MatrixXf h1 = ((net.weight<0>() * x).colwise() + net.bias<0>()).cwiseMax(0.f);
  const Eigen::MatrixXf h2 = ((net.weight<1>() * h1).colwise() + net.bias<1>()).cwiseMax(0.f);
  const Eigen::MatrixXf ref = (net.weight<2>() * h2).colwise() + net.bias<2>();
  CHECK((y - ref).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK_THROWS_AS(net.forward(lirf::Matrix::Zero(4, 2), cache), lirf::Error);
}

TEST_CASE("Mlp backward matches central finite differences for parameters and inputs") {
  lirf::Rng rng(11);
  Net net(rng);
  lirf::Matrix x = lirf::Matrix::Random(3, 5);
  lirf::Matrix c = lirf::Matrix::Random(2, 5);
  Net::Cache cache;
  net.forward(x, cache);
  lirf::Vector grad = lirf::Vector::Zero(Net::num_params);
  lirf::Matrix dx;
  net.backward(x, cache, c, &grad, &dx);
  const float h = 1e-3f;
  int checked = 0;
  for (Eigen::Index i = 0; i < Net::num_params; ++i) {
    Net p = net, m = net;
    p.params()[i] += h;
    m.params()[i] -= h;
    const double fd = (loss(p, x, c) - loss(m, x, c)) / (2.0 * h);
    CHECK_MESSAGE(std::abs(fd - grad[i]) <= 2e-3 + 1e-2 * std::abs(fd), "param " << i);
    ++checked;
  }
  CHECK(checked == Net::num_params);
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      lirf::Matrix xp = x, xm = x;
      xp(i, j) += h;
      xm(i, j) -= h;
      const double fd = (loss(net, xp, c) - loss(net, xm, c)) / (2.0 * h);
      CHECK(std::abs(fd - dx(i, j)) <= 2e-3 + 1e-2 * std::abs(fd));
    }
  // Gradients accumulate: a second backward doubles them.
  lirf::Vector twice = grad;
  net.backward(x, cache, c, &twice, nullptr);
  CHECK((twice - 2 * grad).cwiseAbs().maxCoeff() < 1e-5f);
}

TEST_CASE("Adam minimises a quadratic and applies bias correction on the first step") {
  const lirf::Vector target = (lirf::Vector(4) << 1, -2, 3, 0.5f).finished();
  lirf::Vector p = lirf::Vector::Zero(4);
  lirf::Adam opt(4, {.lr = 0.05});
  // First step: m/(1-b1) = g and sqrt(v/(1-b2)) = |g|, so every coordinate moves by lr.
  lirf::Vector g = 2 * (p - target);
  opt.step(p, g);
  CHECK(p[0] == doctest::Approx(0.05).epsilon(1e-4));
  CHECK(p[1] == doctest::Approx(-0.05).epsilon(1e-4));
  for (int it = 0; it < 2000; ++it) {
    g = 2 * (p - target);
    opt.step(p, g);
  }
  CHECK((p - target).cwiseAbs().maxCoeff() < 1e-2f);
  CHECK(opt.steps() == 2001);
  CHECK_THROWS_AS(lirf::Adam(4, {.lr = -1}), lirf::Error);
  CHECK_THROWS_AS(lirf::Adam(4, {.beta1 = 1.0}), lirf::Error);
}

TEST_CASE("Adam split into two halves gives the one-pass numbers, whichever half runs first") {
  // Sizes below, at and around the SIMD width, so the split meets packets and the scalar tail.
  for (int n : {1, 3, 4, 7, 8, 9, 16, 17, 31, 33, 100, 129}) {
    CAPTURE(n);
    lirf::Rng rng(static_cast<std::uint64_t>(n));
    const lirf::AdamConfig cfg{.lr = 1e-2, .weight_decay = 1e-3};
    lirf::Vector p0(n);
    for (int i = 0; i < n; ++i) p0[i] = static_cast<float>(rng.normal());
    lirf::Vector one = p0, two = p0;
    lirf::Adam a(n, cfg), b(n, cfg);
    int halves_run = 0;
    auto reversed = [&](auto&& f0, auto&& f1) {
      f1();
      f0();
      ++halves_run;
    };
    for (int it = 0; it < 5; ++it) {
      lirf::Vector g(n);
      for (int i = 0; i < n; ++i) g[i] = static_cast<float>(rng.normal());
      a.step(one, g);
      b.step(two, g, reversed);
    }
    CHECK(halves_run == 5);
    CHECK(one == two);
    CHECK(a.first_moment() == b.first_moment());
    CHECK(a.second_moment() == b.second_moment());
    CHECK(b.steps() == 5);
    CHECK(one != p0);
  }
}

TEST_CASE("polyak_update moves the target by tau toward the online parameters") {
  lirf::Vector t = lirf::Vector::Zero(3), o = lirf::Vector::Ones(3);
  lirf::polyak_update(t, o, 0.25f);
  CHECK(t[0] == doctest::Approx(0.25));
  lirf::polyak_update(t, o, 1.0f);
  CHECK(t == o);
}



namespace {
// 3 blocks of (x, y, z, weight) plus a 2-D extra input, as a blocks critic would see.
using Sets = lirf::DeepSets<4, 3, 2, lirf::Mlp<4, 16, 16>, lirf::Mlp<18, 16, 1>>;
double sets_loss(const Sets& net, const lirf::Matrix& x, const lirf::Matrix& c) {
  Sets::Cache cache;
  return (net.forward(x, cache).cast<double>().array() * c.cast<double>().array()).sum();
}
}  // namespace

static_assert(lirf::Network<Sets>);
static_assert(Sets::in_dim == 14);

TEST_CASE("DeepSets output is unchanged under every permutation of the elements") {
  lirf::Rng rng(21);
  Sets net(rng);
  lirf::Matrix x = lirf::Matrix::Random(14, 1);
  Sets::Cache cache;
  const float y0 = net.forward(x, cache)(0, 0);
  int perm[3] = {0, 1, 2};
  int seen = 0;
  do {
    lirf::Matrix xp = x;
    for (int k = 0; k < 3; ++k) xp.block(4 * k, 0, 4, 1) = x.block(4 * perm[k], 0, 4, 1);
    CHECK(net.forward(xp, cache)(0, 0) == doctest::Approx(y0).epsilon(1e-6));
    ++seen;
  } while (std::next_permutation(perm, perm + 3));
  CHECK(seen == 6);
  // ...but it does depend on the elements and on the extra input.
  lirf::Matrix x2 = x;
  x2(0, 0) += 1.0f;
  CHECK(net.forward(x2, cache)(0, 0) != doctest::Approx(y0).epsilon(1e-6));
  x2 = x;
  x2(13, 0) += 1.0f;
  CHECK(net.forward(x2, cache)(0, 0) != doctest::Approx(y0).epsilon(1e-6));
}

TEST_CASE("DeepSets backward matches central finite differences") {
  lirf::Rng rng(22);
  Sets net(rng);
  lirf::Matrix x = lirf::Matrix::Random(14, 4);
  lirf::Matrix c = lirf::Matrix::Random(1, 4);
  Sets::Cache cache;
  net.forward(x, cache);
  lirf::Vector grad = lirf::Vector::Zero(Sets::num_params);
  lirf::Matrix dx;
  net.backward(x, cache, c, &grad, &dx);
  const float h = 1e-3f;
  for (Eigen::Index i = 0; i < Sets::num_params; i += 3) {
    Sets p = net, m = net;
    p.params()[i] += h;
    m.params()[i] -= h;
    const double fd = (sets_loss(p, x, c) - sets_loss(m, x, c)) / (2.0 * h);
    CHECK_MESSAGE(std::abs(fd - grad[i]) <= 2e-3 + 1e-2 * std::abs(fd), "param " << i);
  }
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      lirf::Matrix xp = x, xm = x;
      xp(i, j) += h;
      xm(i, j) -= h;
      const double fd = (sets_loss(net, xp, c) - sets_loss(net, xm, c)) / (2.0 * h);
      CHECK(std::abs(fd - dx(i, j)) <= 2e-3 + 1e-2 * std::abs(fd));
    }
}

namespace {
// Layer sizes that take Mlp's packed-free product paths (lirf/nn/gemm.hpp) with every kind of
// remainder: 80 rows = a full block of row packets plus one, 48 = a partial block, 16-wide
// input (dx through the kernel), a 1-row and a 3-row output (the narrow paths), and a batch
// of 13 = two column tiles and a tail.
using Wide = lirf::Mlp<16, 80, 48, 1>;
using Narrow = lirf::Mlp<5, 32, 48, 3>;

// The forward pass written out in double with plain Eigen, on a flat parameter vector.
template <class Net>
Eigen::MatrixXd reference_forward(const Eigen::VectorXd& params, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd a = x;
  for (int l = 0; l < Net::num_layers; ++l) {
    const Eigen::Map<const Eigen::MatrixXd> w(params.data() + Net::weight_offset(l), Net::dims[l + 1], Net::dims[l]);
    const Eigen::Map<const Eigen::VectorXd> b(params.data() + Net::bias_offset(l), Net::dims[l + 1]);
    a = (w * a).colwise() + b;
    if (l + 1 < Net::num_layers) a = a.cwiseMax(0.0);
  }
  return a;
}

// Forward against the double reference; gradients against its central finite differences
// (in double, with a step small enough that no ReLU kink is crossed).
template <class Net> void check_against_reference(std::uint64_t seed) {
  lirf::Rng rng(seed);
  Net net(rng);
  const lirf::Matrix x = lirf::Matrix::Random(Net::in_dim, 13);
  const lirf::Matrix c = lirf::Matrix::Random(Net::out_dim, 13);
  typename Net::Cache cache;
  const lirf::Matrix y = net.forward(x, cache);
  lirf::Vector grad = lirf::Vector::Zero(Net::num_params);
  lirf::Matrix dx;
  net.backward(x, cache, c, &grad, &dx);
  const Eigen::VectorXd p0 = net.params().template cast<double>();
  const Eigen::MatrixXd x0 = x.cast<double>(), cd = c.cast<double>();
  CHECK((y.cast<double>() - reference_forward<Net>(p0, x0)).cwiseAbs().maxCoeff() < 1e-5);
  auto loss = [&](const Eigen::VectorXd& p, const Eigen::MatrixXd& in) {
    return (reference_forward<Net>(p, in).array() * cd.array()).sum();
  };
  const double h = 1e-6;
  int bad = 0;
  for (Eigen::Index i = 0; i < Net::num_params; ++i) {
    Eigen::VectorXd pp = p0, pm = p0;
    pp[i] += h;
    pm[i] -= h;
    const double fd = (loss(pp, x0) - loss(pm, x0)) / (2 * h);
    if (std::abs(fd - grad[i]) > 1e-4 + 1e-4 * std::abs(fd)) ++bad;
  }
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      Eigen::MatrixXd xp = x0, xm = x0;
      xp(i, j) += h;
      xm(i, j) -= h;
      const double fd = (loss(p0, xp) - loss(p0, xm)) / (2 * h);
      if (std::abs(fd - dx(i, j)) > 1e-4 + 1e-4 * std::abs(fd)) ++bad;
    }
  CHECK(bad == 0);
  // Gradients accumulate.
  lirf::Vector twice = grad;
  net.backward(x, cache, c, &twice, nullptr);
  CHECK((twice - 2 * grad).cwiseAbs().maxCoeff() < 1e-5f);
}
}  // namespace

TEST_CASE("Mlp layers on the packed-free product paths match a double reference and finite differences") {
  check_against_reference<Wide>(31);
  check_against_reference<Narrow>(32);
}

namespace {
// C = L B through gemm::product for an 80-row L (blocks of row packets with a rest, on any SIMD
// width) against a double reference: with B as stored (rs = 1) or transposed (cs = 1), at
// depths where L spans more than L1 and is packed, and beyond the packing buffer.
template <class MakeOut>
void check_product(Eigen::Index depth, Eigen::Index cols, bool transposed_b, MakeOut make_out,
                   double (*finish)(double sum, double bias, double gate, double before)) {
  namespace gemm = lirf::gemm;
  constexpr int rows = 80;
  const lirf::Matrix l = lirf::Matrix::Random(rows, depth);
  const lirf::Matrix b = lirf::Matrix::Random(depth, cols);
  const lirf::Matrix bt = b.transpose();
  const lirf::Vector bias = lirf::Vector::Random(rows);
  const lirf::Matrix gate = lirf::Matrix::Random(rows, cols);
  lirf::Matrix c = lirf::Matrix::Random(rows, cols);
  const lirf::Matrix before = c;
  if (transposed_b)
    gemm::product<rows>(l.data(), rows, depth, bt.data(), cols, 1, cols, make_out(c, bias, gate));
  else
    gemm::product<rows>(l.data(), rows, depth, b.data(), 1, depth, cols, make_out(c, bias, gate));
  const Eigen::MatrixXd sum = l.cast<double>() * b.cast<double>();
  double worst = 0;
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i)
      worst = std::max(worst, std::abs(c(i, j) - finish(sum(i, j), bias[i], gate(i, j), before(i, j))));
  CHECK_MESSAGE(worst < 1e-4 * double(depth), "depth ", depth, " cols ", cols, " transposed ", transposed_b);
}
}  // namespace

TEST_CASE("gemm products match a double reference where L is packed and where it is read in place") {
  if constexpr (lirf::gemm::enabled) {
    namespace gemm = lirf::gemm;
    auto bias_relu = [](lirf::Matrix& c, const lirf::Vector& bias, const lirf::Matrix&) {
      return gemm::BiasOut<true>{c.data(), c.rows(), bias.data()};
    };
    auto add = [](lirf::Matrix& c, const lirf::Vector&, const lirf::Matrix&) {
      return gemm::PlainOut<true>{c.data(), c.rows()};
    };
    auto gated = [](lirf::Matrix& c, const lirf::Vector&, const lirf::Matrix& gate) {
      return gemm::ReluGateOut{c.data(), c.rows(), gate.data()};
    };
    auto relu_of = [](double s, double bias, double, double) { return std::max(s + bias, 0.0); };
    auto plus = [](double s, double, double, double before) { return before + s; };
    auto gate_of = [](double s, double, double gate, double) { return gate > 0 ? s : 0.0; };
    // 80 x 40 floats fit L1 (in place); 80 x 120 and 80 x 300 do not (packed); 600 is deeper
    // than the packing buffer (in place again).
    for (const Eigen::Index depth : {40, 120, 300, 600}) {
      check_product(depth, 13, false, bias_relu, relu_of);
      check_product(depth, 17, true, add, plus);
      check_product(depth, 6, false, gated, gate_of);
    }
  } else {
    MESSAGE("built without SIMD: gemm kernels are not used");
    CHECK_FALSE(lirf::gemm::enabled);
  }
}

TEST_CASE("Mlp backward on chosen columns and on the input tail matches the full backward") {
  lirf::Rng rng(33);
  Wide net(rng);
  const lirf::Matrix x = lirf::Matrix::Random(16, 13);
  const lirf::Matrix dy = lirf::Matrix::Random(1, 13);
  const int cols[] = {0, 2, 3, 7, 12, 5, 9};  // unsorted: Sac's routing does not sort
  const int n = 7;
  // The full backward with zero gradient outside the chosen columns.
  lirf::Matrix masked = lirf::Matrix::Zero(1, 13);
  for (int i = 0; i < n; ++i) masked(0, cols[i]) = dy(0, cols[i]);
  Wide::Cache cache;
  net.forward(x, cache);
  lirf::Matrix dx_full, dx_tail;
  net.backward(x, cache, masked, nullptr, &dx_full);
  Wide::backward_with<3>(net.params().data(), x, cache, masked, nullptr, &dx_tail);
  REQUIRE(dx_tail.rows() == 3);
  CHECK((dx_tail - dx_full.bottomRows(3)).cwiseAbs().maxCoeff() < 1e-6f);
  Wide::Cache work;
  lirf::Matrix dx_cols = lirf::Matrix::Constant(3, 13, 7.0f);
  net.backward_columns<3>(x, cache, dy, cols, n, work, dx_cols);
  const int first[] = {4};  // a second call with fewer columns reuses the buffers
  net.backward_columns<3>(x, cache, dy, first, 1, work, dx_cols);
  for (int i = 0; i < n; ++i)
    CHECK((dx_cols.col(cols[i]) - dx_full.col(cols[i]).tail<3>()).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK(dx_cols(0, 1) == 7.0f);  // other columns untouched
  CHECK(dx_cols.col(4) != dx_cols.col(6));
  CHECK(work.in.cols() == 13);
  lirf::Matrix wrong(3, 12);
  CHECK_THROWS_AS(net.backward_columns<3>(x, cache, dy, cols, n, work, wrong), lirf::Error);
}

TEST_CASE("Mlp backward split into halves of rows gives the plain backward's bits, in any order and on two threads") {
  // 32, 48 and 16 rows: halves of whole packets at widths 4 and 8, a mix at 16; a 3-unit head
  // whose weight gradient never splits (it uses the transposed-weight scratch).
  auto check = [](auto net_tag, std::uint64_t seed) {
    using Net = typename decltype(net_tag)::type;
    lirf::Rng rng(seed);
    const Net net(rng);
    const lirf::Matrix x = lirf::Matrix::Random(Net::in_dim, 37);
    const lirf::Matrix dy = lirf::Matrix::Random(Net::out_dim, 37);
    typename Net::Cache plain_cache, split_cache;
    net.forward(x, plain_cache);
    net.forward(x, split_cache);
    lirf::Vector plain = lirf::Vector::Zero(Net::num_params);
    lirf::Matrix plain_dx;
    net.backward(x, plain_cache, dy, &plain, &plain_dx);
    auto reversed = [](auto&& f0, auto&& f1) { f1(); f0(); };
    auto threaded = [](auto&& f0, auto&& f1) {
      std::thread t([&] { f1(); });
      f0();
      t.join();
    };
    for (int how = 0; how < 2; ++how) {
      CAPTURE(how);
      lirf::Vector grad = lirf::Vector::Zero(Net::num_params);
      lirf::Matrix dx;
      if (how == 0) net.backward(x, split_cache, dy, &grad, &dx, reversed);
      else net.backward(x, split_cache, dy, &grad, &dx, threaded);
      CHECK(grad == plain);
      CHECK(dx == plain_dx);
    }
  };
  check(std::type_identity<lirf::Mlp<12, 32, 48, 16>>{}, 41);
  check(std::type_identity<lirf::Mlp<8, 32, 48, 3>>{}, 42);
}

TEST_CASE("Adam follows the PyTorch formula element by element including the scalar tail") {
  for (double wd : {0.0, 0.01}) {
    const int n = 37;  // not a multiple of any SIMD width
    lirf::Rng rng(34);
    lirf::Vector p(n), g(n);
    for (int i = 0; i < n; ++i) p[i] = float(rng.normal());
    Eigen::VectorXd rp = p.cast<double>(), m = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
    lirf::Adam opt(n, {.lr = 1e-2, .weight_decay = wd});
    for (int t = 1; t <= 5; ++t) {
      for (int i = 0; i < n; ++i) g[i] = float(rng.normal());
      opt.step(p, g);
      const Eigen::VectorXd gd = g.cast<double>() + wd * rp;
      m = 0.9 * m + 0.1 * gd;
      v = 0.999 * v + 0.001 * gd.cwiseProduct(gd);
      const double c1 = 1 - std::pow(0.9, t), c2 = 1 - std::pow(0.999, t);
      rp.array() -= 1e-2 / c1 * m.array() / (v.array().sqrt() / std::sqrt(c2) + 1e-8);
    }
    CHECK((p.cast<double>() - rp).cwiseAbs().maxCoeff() < 1e-5);
  }
  lirf::Adam opt(4, {});
  lirf::Vector p = lirf::Vector::Zero(3), g = lirf::Vector::Zero(3);
  CHECK_THROWS_AS(opt.step(p, g), lirf::Error);
}

// ---- invariants through the public interface ----------------------------------------------------

// backward() read its input as In x batch whatever its real shape: a 2-row input to a 3-input
// network was read 4 floats past its end (heap-buffer-overflow under ASan).
TEST_CASE("Mlp backward rejects an input whose rows differ from in_dim") {
  lirf::Rng rng(41);
  Net net(rng);
  Net::Cache cache;
  const lirf::Matrix x = lirf::Matrix::Random(3, 4), dy = lirf::Matrix::Random(2, 4);
  net.forward(x, cache);
  lirf::Vector grad = lirf::Vector::Zero(Net::num_params);
  lirf::Matrix dx;
  for (Eigen::Index rows : {2, 4}) {
    CAPTURE(rows);
    const lirf::Matrix bad = lirf::Matrix::Random(rows, 4);
    const std::string msg = error_text([&] { net.backward(bad, cache, dy, &grad, &dx); });
    CHECK_MESSAGE(contains(msg, "Mlp::backward: input rows differ from in_dim 3 (got " + std::to_string(rows) + ")"), msg);
    CHECK_THROWS_AS(Net::backward_with(net.params().data(), bad, cache, dy, grad.data(), &dx), lirf::Error);
    CHECK_THROWS_AS(Net::backward_with<1>(net.params().data(), bad, cache, dy, nullptr, &dx), lirf::Error);
    Net::Cache work;
    lirf::Matrix dx_cols = lirf::Matrix::Zero(1, 4);
    const int cols[] = {0, 2};
    CHECK_THROWS_AS(net.backward_columns<1>(bad, cache, dy, cols, 2, work, dx_cols), lirf::Error);
  }
  CHECK((grad.array() == 0).all());  // refused before touching anything
  // A column that is not in the batch.
  Net::Cache work;
  lirf::Matrix dx_cols = lirf::Matrix::Zero(1, 4);
  for (int bad_col : {-1, 4}) {
    const int cols[] = {0, bad_col};
    const std::string msg = error_text([&] { net.backward_columns<1>(x, cache, dy, cols, 2, work, dx_cols); });
    CHECK_MESSAGE(contains(msg, "column index outside the batch of 4 (got " + std::to_string(bad_col) + ")"), msg);
  }
  const int none[] = {0};
  CHECK_THROWS_AS(net.backward_columns<1>(x, cache, dy, none, 5, work, dx_cols), lirf::Error);  // n > batch
  CHECK_THROWS_AS(net.backward_columns<1>(x, cache, dy, none, -1, work, dx_cols), lirf::Error);
  // The right shape still works.
  net.backward(x, cache, dy, &grad, &dx);
  CHECK(dx.rows() == 3);
}

// DeepSets::backward took the batch size from its input alone: an input wider than the last
// forward's batch read gradients past the end of its cache.
TEST_CASE("DeepSets backward rejects an input other than the last forward's shape") {
  lirf::Rng rng(42);
  Sets net(rng);
  Sets::Cache cache;
  const lirf::Matrix x = lirf::Matrix::Random(14, 4), dy = lirf::Matrix::Random(1, 4);
  net.forward(x, cache);
  lirf::Vector grad = lirf::Vector::Zero(Sets::num_params);
  lirf::Matrix dx;
  const std::string wide = error_text([&] { net.backward(lirf::Matrix::Random(14, 6), cache, dy, &grad, &dx); });
  CHECK_MESSAGE(contains(wide, "DeepSets::backward"), wide);
  CHECK(contains(wide, "(got 6)"));
  CHECK_THROWS_AS(net.backward(lirf::Matrix::Random(14, 2), cache, dy, &grad, &dx), lirf::Error);
  const std::string rows = error_text([&] { net.backward(lirf::Matrix::Random(13, 4), cache, dy, &grad, &dx); });
  CHECK_MESSAGE(contains(rows, "input rows differ from in_dim 14 (got 13)"), rows);
  CHECK((grad.array() == 0).all());
  net.backward(x, cache, dy, &grad, &dx);
  CHECK(dx.cols() == 4);
}

namespace {
// Whether a network's parameter vector can change size from outside it (it could when params()
// handed out a Vector&, which forward() then read as num_params long).
template <class N>
constexpr bool params_resizable = requires(N& n) { n.params().conservativeResize(Eigen::Index{1}); } ||
                                  std::is_lvalue_reference_v<decltype(std::declval<N&>().params())>;
}  // namespace

TEST_CASE("a network's parameters cannot be resized through its public interface") {
  CHECK_FALSE(params_resizable<Net>);
  CHECK_FALSE(params_resizable<Sets>);
  CHECK_FALSE(params_resizable<lirf::Mlp<16, 80, 48, 1>>);
  // Writing in place through params() still works and is seen by forward().
  lirf::Rng rng(43);
  Net net(rng);
  Net::Cache cache;
  const lirf::Matrix x = lirf::Matrix::Random(3, 2);
  const lirf::Matrix before = net.forward(x, cache);
  net.params()[Net::bias_offset(2)] += 1.0f;
  CHECK((net.forward(x, cache).row(0) - before.row(0)).cwiseAbs().minCoeff() == doctest::Approx(1.0f));
  CHECK(net.params().size() == Net::num_params);
  CHECK(std::as_const(net).params().size() == Net::num_params);
}

TEST_CASE("set_params replaces a network's parameters and refuses another size") {
  lirf::Rng rng(44);
  Net a(rng), b(rng);
  CHECK(a.params() != b.params());
  a.set_params(b.params());
  CHECK(a.params() == b.params());
  a.set_params(2 * b.params());  // any expression of the right size
  CHECK(a.params() == 2 * b.params());
  const lirf::Vector keep = a.params();
  for (Eigen::Index n : {Eigen::Index{0}, Net::num_params - 1, Net::num_params + 1}) {
    const std::string msg = error_text([&] { a.set_params(lirf::Vector::Zero(n)); });
    CHECK_MESSAGE(contains(msg, "Mlp::set_params: parameter vector size differs from num_params " +
                                    std::to_string(Net::num_params) + " (got " + std::to_string(n) + ")"),
                  msg);
  }
  CHECK(a.params() == keep);
  Sets s(rng), t(rng);
  s.set_params(t.params());
  CHECK(s.params() == t.params());
  CHECK(contains(error_text([&] { s.set_params(lirf::Vector::Zero(3)); }), "DeepSets::set_params"));
}

// A step count of 2^63 - 1 was accepted and the next step overflowed (undefined behaviour); a
// checkpoint carrying it loaded, as did NaN or negative moments.
TEST_CASE("Adam set_state refuses step counts that could overflow and moments that are not finite or negative") {
  lirf::Adam opt(3, {});
  const lirf::Vector m = lirf::Vector::Constant(3, 0.5f), v = lirf::Vector::Constant(3, 0.25f);
  const std::int64_t max = std::numeric_limits<std::int64_t>::max();
  for (std::int64_t t : {max, max - 1'000'000, std::int64_t{1} << 62 | 1, std::int64_t{-1}, std::numeric_limits<std::int64_t>::min()}) {
    const std::string msg = error_text([&] { opt.set_state(m, v, t); });
    CHECK_MESSAGE(contains(msg, "Adam::set_state: step count must be in [0, 4611686018427387904] (got " + std::to_string(t) + ")"), msg);
  }
  lirf::Vector bad = m;
  bad[2] = std::numeric_limits<float>::quiet_NaN();
  CHECK(contains(error_text([&] { opt.set_state(bad, v, 5); }), "first moment must be finite (got nan at index 2)"));
  bad[2] = -std::numeric_limits<float>::infinity();
  CHECK(contains(error_text([&] { opt.set_state(bad, v, 5); }), "first moment must be finite (got -inf at index 2)"));
  CHECK(contains(error_text([&] { opt.set_state(m, bad, 5); }), "second moment must be finite and >= 0 (got -inf at index 2)"));
  lirf::Vector negative = v;
  negative[1] = -1e-30f;
  CHECK(contains(error_text([&] { opt.set_state(m, negative, 5); }), "second moment must be finite and >= 0 (got -1e-30 at index 1)"));
  CHECK(contains(error_text([&] { opt.set_state(lirf::Vector::Zero(2), v, 5); }), "moment size differs"));
  CHECK(opt.steps() == 0);  // nothing refused changed the state
  CHECK((opt.first_moment().array() == 0).all());
  // The largest accepted count still steps, and the moments are taken as given.
  opt.set_state(m, v, std::int64_t{1} << 62);
  lirf::Vector p = lirf::Vector::Zero(3), g = lirf::Vector::Ones(3);
  opt.step(p, g);
  CHECK(opt.steps() == (std::int64_t{1} << 62) + 1);
  CHECK(p.allFinite());
  lirf::Vector zero_v = v;
  zero_v[0] = -0.0f;  // a signed zero is >= 0
  CHECK_NOTHROW(opt.set_state(m, zero_v, 0));

  // The same through a checkpoint, as a resume would load it.
  lirf::CheckpointWriter w;
  w.put("opt/m", m);
  w.put("opt/v", v);
  w.put_int("opt/t", max);
  const auto r = lirf::CheckpointReader::from_bytes(w.bytes());
  CHECK_THROWS_AS(opt.set_state(r.get<lirf::Vector>("opt/m"), r.get<lirf::Vector>("opt/v"), r.get_int("opt/t")), lirf::Error);
}
