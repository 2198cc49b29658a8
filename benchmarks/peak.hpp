#pragma once
// One core's fused multiply-add peak, measured rather than looked up, so that a benchmark's
// GFLOP/s from any machine says how close it is to what that machine can do. The loop keeps
// `chains` independent accumulator packets busy: enough chains to cover the FMA latency times
// the number of FMA pipes on the x86 cores we know (Zen 2/3/4: 5 cycles x 2 pipes; Skylake-X and
// later: 4 x 2), and no loads, so nothing but the FMA units bounds it.
#include <algorithm>
#include <chrono>

#include "lirf/nn/gemm.hpp"

namespace lirf::bench {

struct Peak {
  double gflops = 0;  // the best of 40 repetitions of about 10 ms, one thread
  int width = 0;      // floats per SIMD packet the build uses
};

// The packet FMA of the build's widest SIMD (what lirf's kernels use).
inline Peak measure_fma_peak() {
  namespace ei = Eigen::internal;
  using P = gemm::Packet;
  constexpr int chains = 12;
  constexpr long iterations = 1'000'000;  // about 10 ms a repetition
  double best = 0;
  // The best of many short repetitions: another process or a frequency dip spoils some of them,
  // and a long average would carry that into every ratio printed against it.
  for (int rep = 0; rep < 40; ++rep) {
    P acc[chains];
    for (int c = 0; c < chains; ++c) acc[c] = ei::pset1<P>(Scalar(1) + Scalar(c) * Scalar(1e-3));
    const P a = ei::pset1<P>(Scalar(0.999999f)), b = ei::pset1<P>(Scalar(1e-7f));
    const auto t0 = std::chrono::steady_clock::now();
    // Floating-point chains are not reassociated or folded without -ffast-math, so the loop
    // runs as written; the sum below keeps it from being dropped.
    for (long i = 0; i < iterations; ++i)
      for (int c = 0; c < chains; ++c) acc[c] = ei::pmadd(acc[c], a, b);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Scalar sink = 0;
    for (int c = 0; c < chains; ++c) sink += ei::predux(acc[c]);
    volatile Scalar keep = sink;
    (void)keep;
    best = std::max(best, 2.0 * chains * gemm::width * double(iterations) / s * 1e-9);
  }
  return {best, gemm::width};
}

// 2 m n k: the floating-point operations of an m x k by k x n product.
constexpr double product_flops(double m, double n, double k) { return 2 * m * n * k; }

// Sum over layers of in x out, over all layers or all but the first (a backward pass computes
// no data gradient into the network's input).
template <class Net> constexpr double layer_products(int from) {
  double sum = 0;
  for (int l = from; l < Net::num_layers; ++l) sum += double(Net::dims[l]) * Net::dims[l + 1];
  return sum;
}

// The dense arithmetic of one Sac::update, 2 m n k per product, from its five steps: the actor
// forward on s and s'; both target critics on (s', a'); each critic forward and backward with
// weight gradients; both critics forward on (s, a~); dQ/da~ back through the critic that gives
// the min, one batch's worth of samples in all (data gradients only, into the action rows); the
// actor backward with weight gradients.
template <class Agent> double sac_update_flops(double batch) {
  using A = typename Agent::ActorNet;
  using C = typename Agent::CriticNet;
  constexpr int act_dim = C::in_dim - A::in_dim;
  const double a = layer_products<A>(0), ad = layer_products<A>(1);
  const double c = layer_products<C>(0), cd = layer_products<C>(1);
  const double per_sample = 2 * a + 2 * c + 2 * (2 * c + cd) + 2 * c + (cd + double(C::dims[1]) * act_dim) + (a + ad);
  return 2 * batch * per_sample;
}

}  // namespace lirf::bench
