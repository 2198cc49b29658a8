// sac_update: SAC gradient steps only, at the paper's scale (actor and twin critics 3 x 128
// ReLU, batch 256) for a 32-D observation and an 8-D action.
//   sac_update [--updates N] [--threads 1|2]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "lirf/io/parse.hpp"
#include "lirf/rl/sac.hpp"

int main(int argc, char** argv) try {
  long updates = 2000;
  int threads = 1;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) throw lirf::Error("sac_update", "option needs a value", argv[i]);
    if (!std::strcmp(argv[i], "--updates")) updates = lirf::parse_number<long>(argv[i + 1], "sac_update", argv[i]);
    else if (!std::strcmp(argv[i], "--threads")) threads = lirf::parse_number<int>(argv[i + 1], "sac_update", argv[i]);
    else throw lirf::Error("sac_update", "unknown option", argv[i]);
  }
  lirf::require(updates > 0, "sac_update", "--updates must be positive", updates);
  lirf::Rng rng(1);
  lirf::SacConfig cfg;
  cfg.threads = threads;
  cfg.buffer_size = 100000;
  lirf::Sac<32, 8> sac(cfg, rng);
  for (int i = 0; i < 20000; ++i) {
    const lirf::Vec<32> o = lirf::Vec<32>::Random(), o2 = lirf::Vec<32>::Random();
    sac.observe(o, lirf::Vec<8>::Random(), static_cast<float>(rng.normal()), o2, i % 100 == 99);
  }
  for (int i = 0; i < 20; ++i) sac.update(rng);  // warm caches and buffers
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < updates; ++i) sac.update(rng);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("sac_update threads=%d updates=%ld seconds=%.3f updates_per_s=%.1f\n", threads, updates, s, updates / s);
  return 0;
} catch (const lirf::Error& e) {
  std::fprintf(stderr, "sac_update: %s\n", e.what());
  return 1;
}
