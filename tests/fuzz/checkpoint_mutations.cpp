// A deterministic, seeded mutation fuzzer for the checkpoint reader, run as an ordinary test
// (and so under ASan/UBSan in CI). Valid checkpoints of several shapes are mutated: bit flips,
// interesting bytes, truncations, insertions, deletions, duplicated spans and corrupted length
// fields, half of them re-sealed (size field and checksum fixed up) so that the mutation gets
// past the checksum into the entry parser. Every mutated input must either load data that is
// exactly what its bytes say (written back, it gives the same bytes) or throw lirf::Error:
// never crash, throw anything else, take long, or allocate out of proportion to its size.
// Every 50th input also goes through a real file and must get the same verdict and message.
// The string entries of what loaded also go through ConfigRecord::parse, which reads the stage
// records LirfPipeline::load compares: it too must give lirf::Error or what text() writes back.
//
// LIRF_FUZZ_ITERATIONS (default 200000, sized to keep the ASan build's run short) and
// LIRF_FUZZ_SEED (default 1) change the run; a failure names the seed, shape and iteration to
// replay it. LIRF_FUZZ_VERBOSE=1 prints how often each kind of
// refusal came up (which checks the mutations reach).
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/io/checkpoint.hpp"
#include "lirf/io/config_record.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/mlp.hpp"
#include "support/allocation_peak.hpp"
#include "support/checkpoints.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace ck = lirf::ckpt_detail;
using Bytes = std::vector<unsigned char>;

struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool coin() { return (next() & 1) != 0; }
};

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtoull(v, nullptr, 10) : fallback;
}

// Fixes the size field and the checksum after an edit, so the edit reaches the entry parser.
void reseal(Bytes& b) {
  if (b.size() < ck::kHeaderSize + ck::kChecksumSize) return;
  const std::uint64_t size = b.size();
  for (int i = 0; i < 8; ++i) b[16 + i] = static_cast<unsigned char>(size >> (8 * i));
  b.resize(b.size() - 8);
  ck::put_le(b, ck::fnv1a64(b));
}

// ---- the seeds: valid checkpoints of several shapes -------------------------------------------

Bytes every_kind() { return small_checkpoint().bytes(); }

Bytes empty_checkpoint() { return lirf::CheckpointWriter().bytes(); }

// What a stage checkpoint holds: network parameters and their Adam state.
Bytes learner() {
  using Net = lirf::Mlp<6, 16, 16, 2>;
  lirf::Rng rng(7);
  Net net(rng);
  lirf::Adam opt(Net::num_params, {});
  lirf::Vector grad = lirf::Vector::Constant(Net::num_params, 0.01f);
  lirf::Vector p = net.params();
  opt.step(p, grad);
  lirf::CheckpointWriter w;
  w.put("sac/actor", p);
  w.put("sac/opt/actor/m", opt.first_moment());
  w.put("sac/opt/actor/v", opt.second_moment());
  w.put_int("sac/opt/actor/t", opt.steps());
  w.put_scalar("sac/log_alpha", -0.5);
  w.put_int("stage", 2);
  // A stage's configuration record, as LirfPipeline::save writes it (io/config_record.hpp).
  w.put_string("lirf/config/vice", "lirf_version=0.1.0\nseed=1\nvice.classifier.lr=3e-04\nvice.reward=logit\n");
  return w.bytes();
}

// Edge shapes: empty and 0 x huge matrices, a name of the longest length, binary strings.
Bytes edges() {
  lirf::CheckpointWriter w;
  w.put("empty", lirf::Matrix(0, 3));
  w.put("row", Eigen::RowVectorXd::LinSpaced(5, 0.0, 1.0));
  w.put_string(std::string(255, 'n'), std::string("a\0b\xff", 4));
  w.put_string("e", "");
  w.put_int("min", std::numeric_limits<std::int64_t>::min());
  w.put("p", Eigen::MatrixXd::Constant(4, 2, 1e300));
  Bytes b = w.bytes();
  // A 0 x 2^62 f32 matrix cannot be made through put (Eigen would not allocate it), but is legal.
  Bytes z;
  ck::put_le<std::uint32_t>(z, 1);
  z.push_back('z');
  z.push_back(1);
  ck::put_le<std::uint64_t>(z, 0);
  ck::put_le<std::uint64_t>(z, std::uint64_t{1} << 62);
  b.erase(b.end() - 8, b.end());
  b.insert(b.end(), z.begin(), z.end());
  b[12] = static_cast<unsigned char>(b[12] + 1);  // one more entry (the count is < 256 here)
  ck::put_le<std::uint64_t>(b, 0);  // room for the checksum
  reseal(b);
  return b;
}

// Offsets and widths of every length-like field of a valid checkpoint, found by walking it.
struct Field {
  std::size_t offset, width;
};
std::vector<Field> length_fields(const Bytes& b) {
  std::vector<Field> f = {{12, 4}, {16, 8}};
  const std::uint32_t count = ck::get_le<std::uint32_t>(b.data() + 12);
  std::size_t pos = ck::kHeaderSize;
  for (std::uint32_t k = 0; k < count; ++k) {
    f.push_back({pos, 4});
    const std::uint32_t n = ck::get_le<std::uint32_t>(b.data() + pos);
    pos += 4 + n;
    f.push_back({pos, 1});  // the kind
    const auto kind = static_cast<ck::Kind>(b[pos]);
    pos += 1;
    if (kind == ck::Kind::f32_matrix || kind == ck::Kind::f64_matrix) {
      const std::uint64_t rows = ck::get_le<std::uint64_t>(b.data() + pos);
      const std::uint64_t cols = ck::get_le<std::uint64_t>(b.data() + pos + 8);
      f.push_back({pos, 8});
      f.push_back({pos + 8, 8});
      pos += 16 + (rows * cols == 0 ? 0 : rows * cols * (kind == ck::Kind::f32_matrix ? 4 : 8));
    } else if (kind == ck::Kind::string) {
      f.push_back({pos, 8});
      pos += 8 + ck::get_le<std::uint64_t>(b.data() + pos);
    } else {
      pos += 8;
    }
  }
  REQUIRE(pos + ck::kChecksumSize == b.size());
  return f;
}

std::uint64_t interesting(SplitMix& rng, std::uint64_t near) {
  static constexpr std::uint64_t values[] = {0, 1, 2, 7, 8, 255, 256, 0x7fff, 0xffff, 0x7fffffff, 0x80000000ull,
                                             0xffffffffull, 0x100000000ull, std::uint64_t{1} << 62,
                                             0x7fffffffffffffffull, 0x8000000000000000ull, ~std::uint64_t{0}};
  switch (rng.below(4)) {
    case 0: return values[rng.below(std::size(values))];
    case 1: return near + rng.below(9) - 4;  // off by a few, either way
    case 2: return near * 2 + rng.below(2);
    default: return rng.next() >> rng.below(64);
  }
}

void set_field(Bytes& b, Field f, std::uint64_t v) {
  for (std::size_t i = 0; i < f.width && f.offset + i < b.size(); ++i) b[f.offset + i] = static_cast<unsigned char>(v >> (8 * i));
}
std::uint64_t get_field(const Bytes& b, Field f) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < f.width && f.offset + i < b.size(); ++i) v |= std::uint64_t{b[f.offset + i]} << (8 * i);
  return v;
}

Bytes mutate(const Bytes& seed, const std::vector<Field>& fields, SplitMix& rng) {
  Bytes b = seed;
  const int rounds = 1 + static_cast<int>(rng.below(3));
  for (int r = 0; r < rounds; ++r) {
    const std::size_t n = b.size();
    switch (rng.below(8)) {
      case 0:  // flip 1-8 bits
        for (std::size_t k = 1 + rng.below(8); k > 0 && n > 0; --k) b[rng.below(n)] ^= static_cast<unsigned char>(1u << rng.below(8));
        break;
      case 1:  // an interesting byte
        if (n > 0) b[rng.below(n)] = static_cast<unsigned char>(std::array<int, 6>{0, 0xff, 0x7f, 0x80, 0x01, 0xfe}[rng.below(6)]);
        break;
      case 2:  // truncate
        b.resize(rng.below(n + 1));
        break;
      case 3: {  // insert 1-16 random bytes
        const std::size_t at = rng.below(n + 1), k = 1 + rng.below(16);
        Bytes ins(k);
        for (auto& c : ins) c = static_cast<unsigned char>(rng.next());
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), ins.begin(), ins.end());
        break;
      }
      case 4: {  // delete a span
        if (n == 0) break;
        const std::size_t at = rng.below(n), k = 1 + rng.below(std::min<std::size_t>(32, n - at));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + k));
        break;
      }
      case 5: {  // duplicate a span elsewhere
        if (n == 0) break;
        const std::size_t at = rng.below(n), k = 1 + rng.below(std::min<std::size_t>(64, n - at)), to = rng.below(n + 1);
        const Bytes span(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + k));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(to), span.begin(), span.end());
        break;
      }
      default: {  // corrupt a length field of the seed's layout (twice as likely: it is the point)
        const Field f = fields[rng.below(fields.size())];
        set_field(b, f, interesting(rng, get_field(seed, f)));
        break;
      }
    }
  }
  if (rng.coin()) reseal(b);
  return b;
}

// ---- the oracle --------------------------------------------------------------------------------

// Everything the reader loaded, written back through the writer; for a correct reader this
// is the input again, byte for byte.
Bytes write_back(const lirf::CheckpointReader& r) {
  lirf::CheckpointWriter w;
  copy_checkpoint(r, w, [](const std::string&, lirf::CheckpointWriter&) { return false; });
  return w.bytes();
}

struct Verdict {
  bool loaded = false;
  std::string problem;  // lirf::Error::problem() when refused
  Bytes back;           // write_back() when loaded
};

}  // namespace

TEST_CASE("checkpoint reader survives seeded mutations of valid checkpoints under every sanitizer") {
  const std::uint64_t iterations = env_or("LIRF_FUZZ_ITERATIONS", 200000);
  const std::uint64_t seed = env_or("LIRF_FUZZ_SEED", 1);
  const std::pair<const char*, Bytes> seeds[] = {
      {"every_kind", every_kind()}, {"empty", empty_checkpoint()}, {"learner", learner()}, {"edges", edges()}};
  for (const auto& [name, bytes] : seeds) REQUIRE_NOTHROW(write_back(lirf::CheckpointReader::from_bytes(bytes)));

  TempDir dir("fuzz_checkpoint");
  const std::filesystem::path file = dir.path / "mutant.ckpt";
  std::vector<std::vector<Field>> layouts;
  for (const auto& s : seeds) layouts.push_back(length_fields(s.second));
  SplitMix rng{seed};
  std::uint64_t loaded = 0, refused = 0, via_file = 0, records = 0;
  std::map<std::string, int> reasons;  // refusals with their numbers and names blanked
  double slowest = 0;
  for (std::uint64_t it = 0; it < iterations; ++it) {
    const std::string shape = seeds[it % std::size(seeds)].first;
    const Bytes& original = seeds[it % std::size(seeds)].second;
    const Bytes input = mutate(original, layouts[it % std::size(seeds)], rng);

    auto judge = [&](auto&& read) {
      Verdict v;
      reset_largest_allocation();
      const auto start = std::chrono::steady_clock::now();
      try {
        AllocationCap cap(std::size_t{64} << 20);  // a request this large is a bug here
        const lirf::CheckpointReader r = read();
        v.back = write_back(r);
        v.loaded = true;
      } catch (const lirf::Error& e) {
        v.problem = e.problem();
      } catch (const std::exception& e) {
        FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": threw a non-lirf exception: ", e.what());
      }
      // A hang, not a busy machine: every input is a few KB, so even a shared CI machine under
      // ASan reads one in a small fraction of this.
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      slowest = std::max(slowest, seconds);
      if (seconds > 10.0) FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": took ", seconds, " s");
      // Names, the index and the entry order grow with the input, at most by a few times it.
      if (largest_allocation() > 8 * input.size() + 4096)
        FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": allocated ", largest_allocation(), " bytes at once for ",
             input.size(), " bytes of input");
      return v;
    };
    const Verdict mem = judge([&] { return lirf::CheckpointReader::from_bytes(input); });
    if (mem.loaded) {
      ++loaded;
      if (mem.back != input) FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": loaded data that is not the input");
      const lirf::CheckpointReader r = lirf::CheckpointReader::from_bytes(input);
      for (const std::string& name : r.names()) {
        std::string text;
        try {
          text = r.get_string(name);
        } catch (const lirf::Error&) {
          continue;  // not a string
        }
        try {
          if (lirf::ConfigRecord::parse(text, "fuzz").text() != text)
            FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": a record of '", name, "' reads back otherwise");
          ++records;
        } catch (const lirf::Error&) {
        } catch (const std::exception& e) {
          FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": ConfigRecord::parse threw ", e.what());
        }
      }
    } else {
      ++refused;
      std::string reason;
      bool quoted = false;
      for (char c : mem.problem.substr(0, mem.problem.find("stored"))) {
        if (c == '\'') quoted = !quoted;
        else if (!quoted && (c < '0' || c > '9')) reason += c;
      }
      ++reasons[reason];
    }
    if (it % 50 == 0) {
      ++via_file;
      {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(input.data()), static_cast<std::streamsize>(input.size()));
      }
      const Verdict disk = judge([&] { return lirf::CheckpointReader(file); });
      if (disk.loaded != mem.loaded || disk.problem != mem.problem || disk.back != mem.back)
        FAIL("seed ", seed, " shape ", shape, " iteration ", it, ": the file reader says '", disk.problem,
             "', the memory reader '", mem.problem, "'");
    }
  }
  MESSAGE("fuzzed ", iterations, " inputs (seed ", seed, "): ", loaded, " loaded, ", refused, " refused, ", via_file,
          " also through a file, ", records,
          " string entries parsed as configuration records; slowest ", slowest, " s");
  if (env_or("LIRF_FUZZ_VERBOSE", 0) != 0)
    for (const auto& [reason, n] : reasons) MESSAGE(n, "  ", reason);
  CHECK(loaded + refused == iterations);
  CHECK(refused > iterations / 2);  // the mutations do break things
  CHECK(loaded > 0);                // and some are harmless (e.g. a re-sealed payload flip)
  CHECK(records > 0);
}
