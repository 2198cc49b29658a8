// sac_update: SAC gradient steps only, at the paper's scale (actor and twin critics 3 x 128
// ReLU, batch 256; the door's stage 4 uses 128) for a 32-D observation and an 8-D action.
//   sac_update [--updates N] [--threads 1|2] [--batch N]   (--help lists them)
#include <chrono>
#include <cstdio>

#include "lirf/io/cli.hpp"
#include "lirf/rl/sac.hpp"
#include "peak.hpp"

int main(int argc, char** argv) {
  return lirf::run_program("sac_update", [&]() -> int {
    long updates = 2000;
    int threads = 1;
    int batch = 256;
    lirf::CommandLine cli("sac_update", "SAC gradient steps at the paper's scale (3 x 128 ReLU, batch 256)");
    cli.option("--updates", updates, "timed gradient steps", lirf::within(1L, 100'000'000L));
    cli.option("--threads", threads, "threads per update (the same numbers either way)", lirf::within(1, 2));
    cli.option("--batch", batch, "samples per update (the door's stage 4: 128)", lirf::within(1, 4096));
    if (!cli.parse(argc, argv)) return 0;
    const auto peak = lirf::bench::measure_fma_peak();
    lirf::Rng rng(1);
    lirf::SacConfig cfg;
    cfg.threads = threads;
    cfg.batch_size = batch;
    cfg.buffer_size = 100000;
    using Agent = lirf::Sac<32, 8>;
    Agent sac(cfg, rng);
    for (int i = 0; i < 20000; ++i) {
      const lirf::Vec<32> o = lirf::Vec<32>::Random(), o2 = lirf::Vec<32>::Random();
      sac.observe(o, lirf::Vec<8>::Random(), static_cast<float>(rng.normal()), o2, i % 100 == 99);
    }
    for (int i = 0; i < 20; ++i) sac.update(rng);  // warm caches and buffers
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < updates; ++i) sac.update(rng);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double gflops = lirf::bench::sac_update_flops<Agent>(double(cfg.batch_size)) * updates / s * 1e-9;
    std::printf("fma_peak gflops=%.1f width=%d (one core)\n", peak.gflops, peak.width);
    std::printf("sac_update threads=%d batch=%d updates=%ld seconds=%.3f updates_per_s=%.1f gflops=%.1f peak_fraction=%.2f\n",
                threads, batch, updates, s, updates / s, gflops, gflops / peak.gflops);
    return 0;
  });
}
