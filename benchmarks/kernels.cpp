// kernels: each dense kernel of lirf/nn/gemm.hpp at the shapes one SAC update at the paper's
// scale runs (hidden 128, batch 256, critic input 40), in GFLOP/s and as a fraction of this
// core's measured FMA peak. One thread.
//   kernels [--seconds S]   (--help lists them)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "lirf/io/cli.hpp"
#include "lirf/nn/gemm.hpp"
#include "peak.hpp"

namespace {

using lirf::Scalar;
using Index = Eigen::Index;

std::vector<Scalar> filled(Index n, unsigned salt) {
  std::vector<Scalar> v(static_cast<std::size_t>(n));
  unsigned x = 12345u + salt;
  // Values in (-1, 1) with about half negative, so the ReLU gates pass half the entries.
  for (auto& e : v) e = Scalar((x = x * 1664525u + 1013904223u) >> 8) / Scalar(1 << 24) * 2 - 1;
  return v;
}

// The best rate over batches of about 10 ms until `seconds` have passed, for the same reason
// as the peak: the best batch is the one nothing else disturbed.
template <class Run>
double time_kernel(const char* name, double flops, double seconds, double peak, Run run) {
  using Clock = std::chrono::steady_clock;
  for (int i = 0; i < 3; ++i) run();  // warm caches
  long batch = 1;
  for (auto t = Clock::now(); std::chrono::duration<double>(Clock::now() - t).count() < 0.01; batch *= 2)
    for (long i = 0; i < batch; ++i) run();
  double best = 0;
  const auto start = Clock::now();
  do {
    const auto t0 = Clock::now();
    for (long i = 0; i < batch; ++i) run();
    best = std::max(best, flops * double(batch) / std::chrono::duration<double>(Clock::now() - t0).count() * 1e-9);
  } while (std::chrono::duration<double>(Clock::now() - start).count() < seconds);
  std::printf("kernel %-36s gflops=%6.1f peak_fraction=%.2f\n", name, best, best / peak);
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  return lirf::run_program("kernels", [&]() -> int {
    double seconds = 0.5;
    lirf::CommandLine cli("kernels", "lirf's dense kernels at SAC's shapes: GFLOP/s and fraction of the FMA peak");
    cli.option("--seconds", seconds, "time per kernel", lirf::within(0.001, 100.0));
    if (!cli.parse(argc, argv)) return 0;
    namespace gemm = lirf::gemm;
    if constexpr (!gemm::enabled) {
      std::printf("kernels: built without SIMD, the kernels fall back to Eigen; nothing to measure\n");
      return 0;
    } else {
      const auto peak = lirf::bench::measure_fma_peak();
      std::printf("fma_peak gflops=%.1f width=%d row_packets=%d tile_cols=%d\n", peak.gflops, peak.width,
                  gemm::row_packets, gemm::tile_cols);
      constexpr int H = 128, B = 256, In = 40;
      const auto w = filled(H * H, 1), w0 = filled(H * In, 2), bias = filled(H, 3);
      const auto x = filled(H * B, 4), x0 = filled(In * B, 5), g = filled(H * B, 6);
      std::vector<Scalar> out(H * B), dw(H * H), wt(H * H), q(B);
      using lirf::bench::product_flops;
      double total = 0, weighted = 0;
      // Weights: how many products of each kind one SAC update runs (see sac_update).
      auto add = [&](double gflops, double flops, double per_update) {
        total += flops * per_update;
        weighted += flops * per_update / gflops;
      };
      double f = product_flops(H, B, H);
      add(time_kernel("forward 128x128 . 128x256 +b relu", f, seconds, peak.gflops, [&] {
            gemm::product<H>(w.data(), H, H, x.data(), 1, H, B, gemm::BiasOut<true>{out.data(), H, bias.data()});
          }), f, 16);
      f = product_flops(H, B, In);
      add(time_kernel("forward 128x40 . 40x256 +b relu", f, seconds, peak.gflops, [&] {
            gemm::product<H>(w0.data(), H, In, x0.data(), 1, In, B, gemm::BiasOut<true>{out.data(), H, bias.data()});
          }), f, 6);
      f = product_flops(H, H, B);
      add(time_kernel("weight grad 128x256 . (128x256)^T", f, seconds, peak.gflops, [&] {
            gemm::product<H>(g.data(), H, B, x.data(), H, 1, H, gemm::PlainOut<true>{dw.data(), H});
          }), f, 6);
      f = product_flops(H, B, H);
      add(time_kernel("backprop 128x128 . 128x256 relu gate", f, seconds, peak.gflops, [&] {
            gemm::product<H>(wt.data(), H, H, g.data(), 1, H, B, gemm::ReluGateOut{out.data(), H, x.data()});
          }), f, 10);
      f = product_flops(1, B, H);
      add(time_kernel("narrow 1x128 . 128x256 +b", f, seconds, peak.gflops, [&] {
            gemm::narrow_product<1, H>(w.data(), x.data(), B, q.data(), bias.data());
          }), f, 6);
      time_kernel("transpose 128x128 (as 2 flop/elem)", 2.0 * H * H, seconds, peak.gflops,
                  [&] { gemm::transpose<H, H>(w.data(), wt.data()); });
      const double mix = total / weighted;
      std::printf("kernels gflops=%.1f peak_fraction=%.2f fma_peak_gflops=%.1f width=%d\n", mix, mix / peak.gflops,
                  peak.gflops, peak.width);
      return 0;
    }
  });
}
