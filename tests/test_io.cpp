#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"
#include "lirf/io/checkpoint.hpp"
#include "lirf/io/config_record.hpp"
#include "lirf/io/csv.hpp"
#include "lirf/io/parse.hpp"
#include "lirf/io/progress.hpp"
#include "lirf/nn/network.hpp"
#include "support/allocation_peak.hpp"
#include "support/checkpoints.hpp"
#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using Shape = std::pair<Eigen::Index, Eigen::Index>;

namespace {


std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& p, const std::vector<unsigned char>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class A, class B>
bool same_bits(const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const auto x = a.coeff(i, j), y = b.coeff(i, j);
      if (std::memcmp(&x, &y, sizeof x) != 0) return false;
    }
  return true;
}

// Hand-made checkpoint bytes: fixes the size field and checksum so only the entries matter.
struct Crafted {
  std::vector<unsigned char> b;
  explicit Crafted(std::uint32_t count) {
    b.assign(std::begin(lirf::ckpt_detail::kMagic), std::end(lirf::ckpt_detail::kMagic));
    lirf::ckpt_detail::put_le<std::uint32_t>(b, 1);
    lirf::ckpt_detail::put_le<std::uint32_t>(b, count);
    lirf::ckpt_detail::put_le<std::uint64_t>(b, 0);
  }
  Crafted& u8(std::uint8_t v) { return b.push_back(v), *this; }
  Crafted& u32(std::uint32_t v) { return lirf::ckpt_detail::put_le(b, v), *this; }
  Crafted& u64(std::uint64_t v) { return lirf::ckpt_detail::put_le(b, v), *this; }
  Crafted& name(const std::string& n) {
    u32(static_cast<std::uint32_t>(n.size()));
    b.insert(b.end(), n.begin(), n.end());
    return *this;
  }
  std::vector<unsigned char> sealed() const {
    std::vector<unsigned char> out = b;
    const std::uint64_t size = out.size() + 8;
    for (int i = 0; i < 8; ++i) out[16 + i] = static_cast<unsigned char>(size >> (8 * i));
    lirf::ckpt_detail::put_le(out, lirf::ckpt_detail::fnv1a64(out));
    return out;
  }
};

// Re-seals existing checkpoint bytes after an edit, so the edit is not caught by the checksum.
std::vector<unsigned char> reseal(std::vector<unsigned char> b) {
  b.erase(b.end() - 8, b.end());
  lirf::ckpt_detail::put_le(b, lirf::ckpt_detail::fnv1a64(b));
  return b;
}

}  // namespace

// ---- checkpoints ------------------------------------------------------------------------------

TEST_CASE("checkpoint round trip is bit exact for every entry kind") {
  TempDir dir("io_roundtrip");
  const float qnan_payload = std::bit_cast<float>(0x7fc01234u);
  lirf::Mat<3, 4> fixed = lirf::Mat<3, 4>::Random();
  fixed(0, 0) = -0.0f;
  fixed(1, 0) = std::numeric_limits<float>::denorm_min();
  fixed(2, 0) = qnan_payload;
  fixed(0, 1) = -std::numeric_limits<float>::infinity();
  fixed(1, 1) = std::numeric_limits<float>::max();
  const lirf::Vec<5> vec = lirf::Vec<5>::Random();
  const lirf::Matrix dyn = lirf::Matrix::Random(7, 13);
  const Eigen::MatrixXd dd = Eigen::MatrixXd::Random(4, 9) * 1e300;
  const Eigen::VectorXd dv = Eigen::VectorXd::Random(17);
  Eigen::Matrix<float, 2, 3, Eigen::RowMajor> row_major;
  row_major << 1, 2, 3, 4, 5, 6;
  const lirf::Matrix empty(0, 3);
  const std::string binary("a\0b\xff\n\"", 6);
  const std::string long_text(100000, 'x');

  lirf::CheckpointWriter w;
  w.put("fixed", fixed);
  w.put("vec", vec);
  w.put("dyn", dyn);
  w.put("dd", dd);
  w.put("dv", dv);
  w.put("row_major", row_major);
  w.put("empty", empty);
  w.put("expr", dyn.block(1, 2, 3, 4) * 2.0f);
  w.put_scalar("nan", std::bit_cast<double>(0x7ff8000000abcdefull));
  w.put_scalar("negzero", -0.0);
  w.put_scalar("third", 1.0 / 3.0);
  w.put_int("min", std::numeric_limits<std::int64_t>::min());
  w.put_int("max", std::numeric_limits<std::int64_t>::max());
  w.put_int("minus_one", -1);
  w.put_string("binary", binary);
  w.put_string("empty_string", "");
  w.put_string("long", long_text);
  const fs::path file = dir.path / "all.ckpt";
  w.write(file);
  CHECK(read_bytes(file) == w.bytes());
  CHECK(dir.listing() == std::set<std::string>{"all.ckpt"});

  const lirf::CheckpointReader r(file);
  CHECK(r.names() == std::vector<std::string>{"fixed", "vec", "dyn", "dd", "dv", "row_major", "empty", "expr", "nan",
                                              "negzero", "third", "min", "max", "minus_one", "binary",
                                              "empty_string", "long"});
  CHECK(same_bits(r.get<lirf::Mat<3, 4>>("fixed"), fixed));
  CHECK(same_bits(r.get<lirf::Matrix>("fixed"), fixed));
  CHECK(same_bits(r.get<lirf::Vec<5>>("vec"), vec));
  CHECK(same_bits(r.get<lirf::Vector>("vec"), vec));
  CHECK(same_bits(r.get<lirf::Matrix>("dyn"), dyn));
  CHECK(same_bits(r.get<Eigen::MatrixXd>("dd"), dd));
  CHECK(same_bits(r.get<Eigen::VectorXd>("dv"), dv));
  CHECK(same_bits(r.get<decltype(row_major)>("row_major"), row_major));
  CHECK(same_bits(r.get<lirf::Mat<2, 3>>("row_major"), row_major));  // layout is not part of the value
  CHECK(same_bits(r.get<lirf::Matrix>("empty"), empty));
  CHECK(r.shape("empty") == Shape(0, 3));
  CHECK(same_bits(r.get<lirf::Matrix>("expr"), lirf::Matrix(dyn.block(1, 2, 3, 4) * 2.0f)));
  CHECK(std::bit_cast<std::uint64_t>(r.get_scalar("nan")) == 0x7ff8000000abcdefull);
  CHECK(std::bit_cast<std::uint64_t>(r.get_scalar("negzero")) == std::bit_cast<std::uint64_t>(-0.0));
  CHECK(r.get_scalar("third") == 1.0 / 3.0);
  CHECK(r.get_int("min") == std::numeric_limits<std::int64_t>::min());
  CHECK(r.get_int("max") == std::numeric_limits<std::int64_t>::max());
  CHECK(r.get_int("minus_one") == -1);
  CHECK(r.get_string("binary") == binary);
  CHECK(r.get_string("empty_string").empty());
  CHECK(r.get_string("long") == long_text);
  CHECK(r.has("dyn"));
  CHECK_FALSE(r.has("nope"));

  // Reading into a plain object that already has another size resizes it.
  lirf::Matrix resized(1, 1);
  r.get("dyn", resized);
  CHECK(same_bits(resized, dyn));
}

TEST_CASE("checkpoint writer rejects duplicate and invalid names without changing anything") {
  lirf::CheckpointWriter w;
  w.put_int("step", 1);
  const auto before = w.bytes();
  CHECK(contains(error_text([&] { w.put_int("step", 2); }), "duplicate"));
  CHECK(contains(error_text([&] { w.put("step", Eigen::Vector3f::Zero()); }), "step"));
  CHECK_THROWS_AS(w.put_scalar("", 1.0), lirf::Error);
  CHECK_THROWS_AS(w.put_scalar("two\nlines", 1.0), lirf::Error);
  CHECK_THROWS_AS(w.put_string(std::string(256, 'n'), "v"), lirf::Error);
  w.put_string(std::string(255, 'n'), "v");  // the longest name allowed
  CHECK(w.size() == 2);
  CHECK(w.bytes().size() > before.size());
  CHECK(lirf::CheckpointReader::from_bytes(w.bytes()).get_int("step") == 1);
}

TEST_CASE("checkpoint of another format version is rejected naming both versions") {
  TempDir dir("io_version");
  auto bytes = small_checkpoint().bytes();
  bytes[8] = 2;  // version 2, with a checksum that matches, as a future writer would make it
  const fs::path file = dir.path / "v2.ckpt";
  write_bytes(file, reseal(bytes));
  const std::string msg = error_text([&] { lirf::CheckpointReader r(file); });
  CHECK(contains(msg, "version"));
  CHECK(contains(msg, "expected 1"));
  CHECK(contains(msg, "got 2"));
  CHECK(contains(msg, file.string()));
}

TEST_CASE("checkpoint with a flipped byte fails the checksum") {
  TempDir dir("io_checksum");
  const auto good = small_checkpoint().bytes();
  const fs::path file = dir.path / "flip.ckpt";
  for (std::size_t at : {std::size_t{24}, std::size_t{40}, good.size() / 2, good.size() - 9, good.size() - 1}) {
    auto bad = good;
    bad[at] ^= 0x10;
    write_bytes(file, bad);
    const std::string msg = error_text([&] { lirf::CheckpointReader r(file); });
    CHECK_MESSAGE(contains(msg, "checksum"), "offset ", at, ": ", msg);
  }
  // Every single-bit flip anywhere, header included, is an error and never a crash.
  for (std::size_t at = 0; at < good.size(); ++at)
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = good;
      bad[at] = static_cast<unsigned char>(bad[at] ^ (1u << bit));
      CHECK_THROWS_AS(lirf::CheckpointReader::from_bytes(bad), lirf::Error);
    }
  write_bytes(file, good);
  CHECK(lirf::CheckpointReader(file).get_string("env") == "pendulum");
}

TEST_CASE("truncated checkpoint is an error at every offset") {
  TempDir dir("io_truncated");
  const auto good = small_checkpoint().bytes();
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::vector<unsigned char> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string msg = error_text([&] { lirf::CheckpointReader::from_bytes(cut); });
    CHECK_MESSAGE(contains(msg, "truncated at offset " + std::to_string(n)), msg);
  }
  // The same through real files, at a few offsets.
  const fs::path file = dir.path / "cut.ckpt";
  for (std::size_t n : {std::size_t{0}, std::size_t{5}, std::size_t{23}, std::size_t{60}, good.size() - 1}) {
    write_bytes(file, std::vector<unsigned char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    const std::string msg = error_text([&] { lirf::CheckpointReader r(file); });
    CHECK_MESSAGE(contains(msg, "truncated"), msg);
    CHECK(contains(msg, file.string()));
  }
  // Extra bytes at the end are not silently ignored either.
  auto longer = good;
  longer.push_back(0);
  CHECK(contains(error_text([&] { lirf::CheckpointReader::from_bytes(longer); }), "trailing"));
}

TEST_CASE("crafted checkpoint with a valid checksum but hostile lengths is an error") {
  auto fails = [](const Crafted& c) { return error_text([&] { lirf::CheckpointReader::from_bytes(c.sealed()); }); };
  const std::uint64_t huge = std::uint64_t{1} << 62;
  // A matrix whose rows * cols * 4 overflows 64 bits.
  CHECK(contains(fails(Crafted(1).name("m").u8(1).u64(huge).u64(huge)), "'m'"));
  CHECK(contains(fails(Crafted(1).name("m").u8(2).u64(~std::uint64_t{0}).u64(1)), "shape"));
  CHECK(contains(fails(Crafted(1).name("m").u8(1).u64(2).u64(2).u64(0)), "truncated"));  // 8 bytes for 16
  CHECK(contains(fails(Crafted(1).name("s").u8(5).u64(huge)), "truncated"));
  CHECK(contains(fails(Crafted(1).u32(0xffffffffu)), "name length"));
  CHECK(contains(fails(Crafted(1).u32(0)), "name length"));
  CHECK(contains(fails(Crafted(1).name("bad\tname").u8(4).u64(0)), "control"));
  CHECK(contains(fails(Crafted(1).name("k").u8(9).u64(0)), "unknown kind"));
  CHECK(contains(fails(Crafted(2).name("i").u8(4).u64(0).name("i").u8(4).u64(1)), "duplicate"));
  CHECK(contains(fails(Crafted(5).name("i").u8(4).u64(0)), "truncated"));  // fewer entries than counted
  CHECK(contains(fails(Crafted(0).name("i").u8(4).u64(0)), "after the last entry"));
  CHECK(contains(fails(Crafted(0).u64(0)), "after the last entry"));
  // Zero-sized matrices with a large other dimension are legal and allocate nothing.
  const auto r = lirf::CheckpointReader::from_bytes(Crafted(1).name("z").u8(1).u64(0).u64(huge).sealed());
  CHECK(r.get<lirf::Matrix>("z").cols() == static_cast<Eigen::Index>(huge));
  // A declared size smaller than a header is refused before anything is read by it.
  auto tiny = small_checkpoint().bytes();
  for (int i = 0; i < 8; ++i) tiny[16 + i] = i == 0 ? 4 : 0;
  CHECK_THROWS_AS(lirf::CheckpointReader::from_bytes(tiny), lirf::Error);
  std::vector<unsigned char> not_ours = {'P', 'K', 3, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  CHECK(contains(error_text([&] { lirf::CheckpointReader::from_bytes(not_ours); }), "magic"));
}

TEST_CASE("reading a wrong shape into a fixed size matrix names the entry and both shapes") {
  lirf::CheckpointWriter w;
  w.put("actor/w1", lirf::Mat<3, 4>::Ones());
  w.put("actor/b1", lirf::Vec<3>::Ones());
  const auto r = lirf::CheckpointReader::from_bytes(w.bytes());

  const std::string msg = error_text([&] { r.get<lirf::Mat<4, 3>>("actor/w1"); });
  CHECK(contains(msg, "shape"));
  CHECK(contains(msg, "actor/w1"));
  CHECK(contains(msg, "expected 4x3"));
  CHECK(contains(msg, "stored 3x4"));
  CHECK(contains(error_text([&] { r.get<lirf::Vec<3>>("actor/w1"); }), "expected 3x1"));
  CHECK(contains(error_text([&] { r.get<lirf::Vec<4>>("actor/b1"); }), "shape"));
  // A row vector is not a column vector even with the same number of elements.
  CHECK(contains(error_text([&] { r.get<Eigen::RowVectorXf>("actor/b1"); }), "expected 1x?"));
  // Bounded dynamic sizes must also fit.
  CHECK(contains(error_text([&] { r.get<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, 0, 2, 4>>("actor/w1"); }),
                 "shape"));
  // Partly dynamic destinations only check their fixed dimension.
  CHECK(r.get<Eigen::Matrix<float, Eigen::Dynamic, 4>>("actor/w1").rows() == 3);
  CHECK(contains(error_text([&] { r.get<Eigen::Matrix<float, Eigen::Dynamic, 3>>("actor/w1"); }), "shape"));
  // A failed get leaves the destination untouched.
  lirf::Mat<4, 3> keep = lirf::Mat<4, 3>::Constant(7.0f);
  CHECK_THROWS_AS(r.get("actor/w1", keep), lirf::Error);
  CHECK((keep.array() == 7.0f).all());
}

TEST_CASE("dtype mismatch kind mismatch and missing entries are errors naming the entry") {
  lirf::CheckpointWriter w;
  w.put("q/w", Eigen::MatrixXf::Ones(2, 2));
  w.put_scalar("alpha", 0.2);
  w.put_int("step", 5);
  const auto r = lirf::CheckpointReader::from_bytes(w.bytes(), "mem.ckpt");

  const std::string dtype = error_text([&] { r.get<Eigen::MatrixXd>("q/w"); });
  CHECK(contains(dtype, "dtype"));
  CHECK(contains(dtype, "q/w"));
  CHECK(contains(error_text([&] { r.get_scalar("step"); }), "'step' is not a scalar"));
  CHECK(contains(error_text([&] { r.get_int("alpha"); }), "alpha"));
  CHECK(contains(error_text([&] { r.get_string("q/w"); }), "q/w"));
  CHECK(contains(error_text([&] { r.get<lirf::Matrix>("alpha"); }), "not a matrix"));
  const std::string missing = error_text([&] { r.get<lirf::Matrix>("critic/w"); });
  CHECK(contains(missing, "critic/w"));
  CHECK(contains(missing, "mem.ckpt"));
  CHECK(contains(error_text([&] { r.get_scalar("beta"); }), "beta"));
  CHECK(contains(error_text([&] { r.shape("gamma"); }), "gamma"));
}

TEST_CASE("get_into fills an existing parameter buffer in place") {
  lirf::CheckpointWriter w;
  w.put("layer", lirf::Vec<4>(1, 2, 3, 4));
  w.put("mat", lirf::Mat<2, 2>(lirf::Mat<2, 2>::Identity()));
  const auto r = lirf::CheckpointReader::from_bytes(w.bytes());

  lirf::Vector params = lirf::Vector::Constant(8, -1.0f);
  r.get_into("layer", params.segment(2, 4));  // a temporary block
  CHECK(params == (lirf::Vector(8) << -1, -1, 1, 2, 3, 4, -1, -1).finished());

  std::vector<float> raw(4, 0.0f);
  r.get_into("mat", Eigen::Map<lirf::Mat<2, 2>>(raw.data()));
  CHECK(raw == std::vector<float>{1, 0, 0, 1});

  lirf::Vector other = lirf::Vector::Zero(4);
  Eigen::Ref<lirf::Vector> ref(other);
  r.get_into("layer", ref);  // an lvalue Ref
  CHECK(other == lirf::Vec<4>(1, 2, 3, 4));

  // In place means no resizing: the buffer must have the stored shape.
  const std::string msg = error_text([&] { r.get_into("layer", params.segment(0, 5)); });
  CHECK(contains(msg, "shape"));
  CHECK(contains(msg, "layer"));
  CHECK(contains(msg, "expected 5x1"));
  CHECK_THROWS_AS(r.get_into("layer", params), lirf::Error);
  CHECK_THROWS_AS(r.get_into("layer", params.transpose().segment(0, 4)), lirf::Error);
  Eigen::VectorXd doubles(4);
  CHECK(contains(error_text([&] { r.get_into("layer", doubles); }), "dtype"));
}

TEST_CASE("missing checkpoint file or a directory is an error naming the path") {
  TempDir dir("io_missing");
  const fs::path file = dir.path / "nope.ckpt";
  const std::string msg = error_text([&] { lirf::CheckpointReader r(file); });
  CHECK(contains(msg, file.string()));
  CHECK(contains(msg, "cannot open"));
  CHECK(contains(error_text([&] { lirf::CheckpointReader r(dir.path); }), dir.path.string()));
}

TEST_CASE("checkpoint write into a missing directory fails and leaves no file") {
  TempDir dir("io_nodir");
  const fs::path file = dir.path / "absent" / "stage1.ckpt";
  const std::string msg = error_text([&] { small_checkpoint().write(file); });
  CHECK(contains(msg, file.string()));
  CHECK_FALSE(fs::exists(dir.path / "absent"));
  CHECK(dir.listing().empty());
  CHECK_THROWS_AS(small_checkpoint().write(dir.path / ""), lirf::Error);  // no file name
}

TEST_CASE("checkpoint write over a directory fails and leaves it and no temporary") {
  TempDir dir("io_overdir");
  const fs::path target = dir.path / "stage.ckpt";
  fs::create_directories(target);
  write_bytes(target / "keep.txt", {'h', 'i'});
  const std::string msg = error_text([&] { small_checkpoint().write(target); });
  CHECK(contains(msg, target.string()));
  CHECK(dir.listing() == std::set<std::string>{"stage.ckpt"});
  CHECK(fs::is_directory(target));
  CHECK(read_bytes(target / "keep.txt") == std::vector<unsigned char>{'h', 'i'});
}

TEST_CASE("a checkpoint write that fails midway keeps the old checkpoint") {
  TempDir dir("io_midway");
  const fs::path file = dir.path / "stage2.ckpt";
  lirf::CheckpointWriter old_w;
  old_w.put("actor", lirf::Vec<3>(1, 2, 3));
  old_w.write(file);
  const auto old_bytes = read_bytes(file);

  // A new checkpoint larger than the file size limit: write() gets EFBIG part way through the
  // temporary. RLIMIT_FSIZE binds root too, unlike permissions.
  lirf::CheckpointWriter new_w;
  new_w.put("actor", lirf::Matrix::Random(512, 512));  // 1 MiB
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  auto* old_handler = std::signal(SIGXFSZ, SIG_IGN);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
  std::string msg;
  try {
    new_w.write(file);
  } catch (const lirf::Error& e) {
    msg = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);

  CHECK(contains(msg, "cannot write"));
  CHECK(contains(msg, file.string()));
  CHECK(read_bytes(file) == old_bytes);
  CHECK(lirf::CheckpointReader(file).get<lirf::Vec<3>>("actor") == lirf::Vec<3>(1, 2, 3));
  CHECK(dir.listing() == std::set<std::string>{"stage2.ckpt"});

  // With the limit lifted the same write replaces the old checkpoint completely.
  new_w.write(file);
  const lirf::CheckpointReader r(file);
  CHECK(r.names() == std::vector<std::string>{"actor"});
  CHECK(r.shape("actor") == Shape(512, 512));
  CHECK(dir.listing() == std::set<std::string>{"stage2.ckpt"});
}

TEST_CASE("a refused put before writing keeps the old checkpoint") {
  TempDir dir("io_refused");
  const fs::path file = dir.path / "s.ckpt";
  small_checkpoint().write(file);
  const auto before = read_bytes(file);
  lirf::CheckpointWriter w;
  auto build_and_write = [&] {
    w.put_int("step", 1);
    w.put_int("bad name\n", 2);
    w.write(file);
  };
  CHECK_THROWS_AS(build_and_write(), lirf::Error);
  CHECK(read_bytes(file) == before);
}

// A FIFO opened for reading blocks until a writer comes, so the reader must refuse it before
// any open. Should it block anyway (as it once did), a watchdog opens the write end after 3 s,
// which releases it: the test then fails on the time taken and never hangs.
TEST_CASE("a checkpoint path that is a FIFO is an error at once and never blocks") {
  TempDir dir("io_fifo");
  const fs::path fifo = dir.path / "stage.ckpt";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const fs::path link = dir.path / "link.ckpt";
  fs::create_symlink(fifo, link);
  for (const fs::path& path : {fifo, link}) {
    CAPTURE(path);
    std::atomic<bool> done{false}, rescued{false};
    std::thread watchdog([&] {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
      while (!done && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      while (!done) {
        // Non-blocking: fails with ENXIO until a reader waits in open().
        const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd >= 0) {
          rescued = true;
          ::close(fd);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    const auto start = std::chrono::steady_clock::now();
    const std::string msg = error_text([&] { lirf::CheckpointReader r(path); });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    done = true;
    watchdog.join();
    CHECK_FALSE(rescued);
    CHECK(seconds < 1.0);
    CHECK_MESSAGE(contains(msg, "not a regular file (a FIFO)"), msg);
    CHECK(contains(msg, path.string()));
  }
  // Other special files are refused the same way, naming what they are.
  CHECK(contains(error_text([] { lirf::CheckpointReader r("/dev/null"); }), "not a regular file (a character device)"));
  CHECK(contains(error_text([&] { lirf::CheckpointReader r(dir.path); }), "not a regular file (a directory)"));
}

namespace {
// A sparse file of `size` bytes whose first bytes are `head`; REQUIREs that it takes almost no
// disk, so the test never fills a disk that does not do sparse files.
void sparse_file(const fs::path& p, const std::vector<unsigned char>& head, std::uint64_t size) {
  write_bytes(p, head);
  fs::resize_file(p, size);
  struct ::stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  REQUIRE(static_cast<std::uint64_t>(st.st_size) == size);
  REQUIRE_MESSAGE(static_cast<std::uint64_t>(st.st_blocks) * 512 < (std::uint64_t{16} << 20),
                  "the file system does not keep the file sparse");
}
}  // namespace

// Reading a whole file sized by its apparent size allocated 64 GiB before looking at a byte.
// The reader must look at the header first and bound what it allocates by what the header
// and the file can hold; a single request above 16 MiB fails the test (the cap turns it into
// std::bad_alloc before malloc, so unfixed code fails cleanly instead of exhausting memory).
TEST_CASE("a checkpoint with a huge apparent size is refused from its header without allocating it") {
  TempDir dir("io_sparse");
  // 64 GiB, or more than this machine's memory if it has more: a file no machine here can load.
  const auto memory = static_cast<std::uint64_t>(::sysconf(_SC_PHYS_PAGES)) * static_cast<std::uint64_t>(::sysconf(_SC_PAGE_SIZE));
  const std::uint64_t huge = std::max<std::uint64_t>(std::uint64_t{64} << 30, (memory / (1u << 30) + 1) << 30);
  const auto good = small_checkpoint().bytes();
  // The header of a valid checkpoint that claims to be `huge` bytes long.
  std::vector<unsigned char> claims(good.begin(), good.begin() + 24);
  for (int i = 0; i < 8; ++i) claims[16 + i] = static_cast<unsigned char>(huge >> (8 * i));

  struct Case {
    const char* file;
    std::vector<unsigned char> head;
    const char* expect;
  };
  const Case cases[] = {
      {"zeros.ckpt", {}, "bad magic"},                       // truncate -s 64G
      {"grown.ckpt", good, "trailing bytes"},                // a good checkpoint, extended
      {"claims.ckpt", claims, "more than this machine's memory"},  // a header that agrees with the size
  };
  for (const Case& c : cases) {
    const std::string file = c.file;
    CAPTURE(file);
    const fs::path p = dir.path / c.file;
    sparse_file(p, c.head, huge);
    std::string msg;
    const auto start = std::chrono::steady_clock::now();
    reset_largest_allocation();
    {
      AllocationCap cap(std::size_t{16} << 20);
      msg = error_text([&] { lirf::CheckpointReader r(p); });
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(largest_allocation() < (std::size_t{1} << 20));
    CHECK(seconds < 5.0);  // not read through either
    CHECK_MESSAGE(contains(msg, c.expect), msg);
    CHECK(contains(msg, p.string()));
    fs::remove(p);
  }
}

namespace {
// A PID that is certainly dead: a child that has exited and been reaped.
pid_t reaped_child() {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) ::_exit(0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return pid;
}
long pid_max() {
  std::ifstream in("/proc/sys/kernel/pid_max");
  long v = 0;
  in >> v;
  return v > 0 ? v : 4194304;  // the kernel's largest pid_max
}
}  // namespace

// A write killed between creating its temporary and the rename leaves <target>.tmp.PID.N
// behind. The next write to the same target removes those of dead processes (kill(PID, 0)
// fails with ESRCH) and nothing else: not a live process's (this one's), not other targets',
// not names that merely look alike, not directories or symlinks.
TEST_CASE("stale checkpoint temporaries of dead writers are swept at the next write and live ones kept") {
  TempDir dir("io_sweep");
  const std::string dead_high = std::to_string(pid_max() + 1);  // above pid_max: never a process
  const std::string dead_child = std::to_string(reaped_child());
  const std::string self = std::to_string(::getpid());
  const std::vector<unsigned char> junk(4096, 0xab);
  const std::vector<std::string> stale = {"stage.ckpt.tmp." + dead_high + ".0", "stage.ckpt.tmp." + dead_child + ".17"};
  const std::vector<std::string> kept = {
      "stage.ckpt.tmp." + self + ".999999",  // a live writer: this process
      "stage.ckpt.tmp.1.0",                  // PID 1 is always alive
      "other.ckpt.tmp." + dead_high + ".0",  // another target's
      "stage.ckpt.tmp." + dead_high + ".0.bak",
      "stage.ckpt.tmp." + dead_high + ".",
      "stage.ckpt.tmp." + dead_high,
      "stage.ckpt.tmp.+" + dead_high + ".0",
      "stage.ckpt.tmp." + dead_high + ".x",
      "stage.ckpt.tmp..0",
      "xstage.ckpt.tmp." + dead_high + ".0",
      "stage.ckpt.tmp.0." + dead_high,  // PID 0 is not a process but means "my group" to kill()
      "stage.ckpt.tmp.0" + dead_high + ".0",  // not as a writer spells its PID
      "stage.ckpt.tmp." + dead_high + ".00",
      "stage.ckpt.tmp.99999999999999999999.0",  // no pid_t
  };
  for (const auto& name : stale) write_bytes(dir.path / name, junk);
  for (const auto& name : kept) write_bytes(dir.path / name, junk);
  fs::create_directory(dir.path / ("stage.ckpt.tmp." + dead_high + ".1"));
  write_bytes(dir.path / "elsewhere", junk);
  fs::create_symlink(dir.path / "elsewhere", dir.path / ("stage.ckpt.tmp." + dead_high + ".2"));

  small_checkpoint().write(dir.path / "stage.ckpt");

  std::set<std::string> expected(kept.begin(), kept.end());
  expected.insert({"stage.ckpt", "stage.ckpt.tmp." + dead_high + ".1", "elsewhere", "stage.ckpt.tmp." + dead_high + ".2"});
  CHECK(dir.listing() == expected);
  for (const auto& name : stale) CHECK_MESSAGE(!fs::exists(dir.path / name), name);
  CHECK(read_bytes(dir.path / "elsewhere") == junk);  // a symlink's target is never touched
  CHECK(lirf::CheckpointReader(dir.path / "stage.ckpt").get_string("env") == "pendulum");
}

// The checks a loader runs on what a checkpoint gave it before using it (issue 19.8: an
// empty P, a negative counter or NaN parameters loaded and failed a minute later).
TEST_CASE("require_finite and ranged integers name the entry and the value") {
  lirf::CheckpointWriter w;
  lirf::Vector params = lirf::Vector::LinSpaced(5, 0, 1);
  params[3] = std::numeric_limits<float>::quiet_NaN();
  Eigen::MatrixXd states = Eigen::MatrixXd::Zero(3, 4);
  states(2, 1) = -std::numeric_limits<double>::infinity();
  w.put("sac/actor", params);
  w.put("positives", states);
  w.put_int("updates", -3);
  w.put_int("next", 7);
  const auto r = lirf::CheckpointReader::from_bytes(w.bytes(), "stage.ckpt");

  const std::string nan = error_text([&] { lirf::require_finite(r.get<lirf::Vector>("sac/actor"), "load", "sac/actor"); });
  CHECK_MESSAGE(nan == "load: sac/actor must be finite (got nan at index 3)", nan);
  const std::string inf = error_text([&] { lirf::require_finite(r.get<Eigen::MatrixXd>("positives"), "load", "positives"); });
  CHECK_MESSAGE(inf == "load: positives must be finite (got -inf at row 2, column 1)", inf);
  CHECK_NOTHROW(lirf::require_finite(lirf::Vector::Zero(0), "load", "empty"));
  CHECK_NOTHROW(lirf::require_finite(Eigen::MatrixXd::Ones(2, 2), "load", "ones"));
  CHECK(contains(error_text([&] { lirf::require_each(lirf::Vec<2>(1, -1), [](float v) { return v >= 0; }, "f", "v must be >= 0"); }),
                 "f: v must be >= 0 (got -1 at index 1)"));
  lirf::require_finite(1.5, "the scalar overload", "still works");

  const std::string negative = error_text([&] { r.get_int("updates", 0, std::numeric_limits<std::int64_t>::max()); });
  CHECK_MESSAGE(contains(negative, "checkpoint stage.ckpt: entry 'updates' must be in [0, 9223372036854775807] (got -3)"), negative);
  CHECK(r.get_int("next", 0, 7) == 7);
  CHECK(contains(error_text([&] { r.get_int("next", 0, 6); }), "(got 7)"));
  CHECK(contains(error_text([&] { r.get_int("missing", 0, 6); }), "no entry named 'missing'"));
}

// ---- CSV ----------------------------------------------------------------------------------------

namespace {
enum class Colour { red, green };
inline const char* enum_name(Colour c) { return c == Colour::red ? "red" : "green"; }
enum class Plain { a, b };
struct Inner {
  float threshold = 0.5f;
  Colour colour = Colour::green;
  template <class V>
  void visit_fields(V&& v) const {
    v("threshold", threshold);
    v("colour", colour);
  }
};
struct Outer {
  double lr = 3e-4;
  long steps = 100'000;
  bool on = true;
  double missing = std::numeric_limits<double>::quiet_NaN();
  double zero = -0.0;
  std::int64_t low = std::numeric_limits<std::int64_t>::min();
  Plain plain = Plain::b;
  Inner inner;
  std::optional<Inner> maybe;
  int threads = 2;
  template <class V>
  void visit_fields(V&& v) const {
    v("lr", lr);
    v("steps", steps);
    v("on", on);
    v("missing", missing);
    v("zero", zero);
    v("low", low);
    v("plain", plain);
    v("inner", inner);
    v("maybe", maybe);
    v("threads", threads, lirf::same_results);
  }
};
}  // namespace

TEST_CASE("ConfigRecord writes one readable key=value line per field and reads it back") {
  lirf::ConfigRecord r;
  r.add("version", "0.1.0");
  Outer o;
  r.add_value("", o);
  const std::string expected =
      "version=0.1.0\nlr=3e-04\nsteps=100000\non=true\nmissing=nan\nzero=-0\nlow=-9223372036854775808\nplain=1\n"
      "inner.threshold=0.5\ninner.colour=green\nmaybe=none\n";
  CHECK(r.text() == expected);
  o.maybe = Inner{0.25f, Colour::red};
  lirf::ConfigRecord nested;
  nested.add_value("cfg", o);
  CHECK(contains(nested.text(), "cfg.lr=3e-04\n"));
  CHECK(contains(nested.text(), "cfg.maybe.threshold=0.25\ncfg.maybe.colour=red\n"));
  CHECK(!contains(nested.text(), "threads"));  // same_results: not recorded
  const lirf::ConfigRecord back = lirf::ConfigRecord::parse(r.text(), "here");
  CHECK(back.lines() == r.lines());
  CHECK(back.text() == expected);
  CHECK(!lirf::ConfigRecord::first_difference(r, back));
  // Values that read back to other bits are other text.
  lirf::ConfigRecord a, b;
  a.add_value("x", 0.1);
  b.add_value("x", std::nextafter(0.1, 1.0));
  CHECK(a.text() != b.text());
}

TEST_CASE("ConfigRecord names the first differing key with both values and refuses malformed text") {
  const auto rec = [](const std::string& text) { return lirf::ConfigRecord::parse(text, "ckpt x"); };
  const lirf::ConfigRecord here = rec("seed=2\nsteps=10\nlr=0.1\n");
  auto d = lirf::ConfigRecord::first_difference(here, rec("seed=1\nsteps=20\nlr=0.1\n"));
  REQUIRE(d);
  CHECK(d->key == "seed");
  CHECK(d->here == "2");
  CHECK(d->there == "1");
  d = lirf::ConfigRecord::first_difference(here, rec("steps=10\nseed=2\n"));  // order does not matter, a key does
  REQUIRE(d);
  CHECK((d->key == "lr" && d->here == "0.1" && d->there == "absent"));
  d = lirf::ConfigRecord::first_difference(here, rec("lr=0.1\nseed=2\nsteps=10\nold=3\n"));
  REQUIRE(d);
  CHECK((d->key == "old" && d->here == "absent" && d->there == "3"));
  CHECK(!lirf::ConfigRecord::first_difference(here, rec("lr=0.1\nsteps=10\nseed=2\n")));
  CHECK(!lirf::ConfigRecord::first_difference(rec(""), rec("")));
  // A line one record lacks and the other holds at a neutral value is no difference, under any
  // config that holds the field; at another value it is.
  const lirf::ConfigRecord::Neutral neutral[] = {{"added", "true"}, {"gone", "0"}};
  CHECK(!lirf::ConfigRecord::first_difference(rec("a.added=true\nseed=2\n"), rec("seed=2\nb.gone=0\n"), neutral));
  d = lirf::ConfigRecord::first_difference(rec("a.added=false\nseed=2\n"), rec("seed=2\n"), neutral);
  REQUIRE(d);
  CHECK((d->key == "a.added" && d->here == "false" && d->there == "absent"));
  d = lirf::ConfigRecord::first_difference(rec("seed=2\n"), rec("seed=2\nb.gone=0.5\n"), neutral);
  REQUIRE(d);
  CHECK((d->key == "b.gone" && d->there == "0.5"));
  d = lirf::ConfigRecord::first_difference(rec("a.added=true\n"), rec("a.added=false\n"), neutral);
  REQUIRE(d);  // both hold it: compared as any other
  CHECK(d->there == "false");
  CHECK(lirf::ConfigRecord::first_difference(rec("added=true\n"), rec(""), neutral) == std::nullopt);

  CHECK(contains(error_text([&] { rec("seed=1\nsteps"); }), "ckpt x: configuration record: line 2 is not ended by a line break"));
  CHECK(contains(error_text([&] { rec("seed=1\nsteps\n"); }), "line 2 is not key=value (got steps)"));
  CHECK(contains(error_text([&] { rec("=1\n"); }), "line 1 is not key=value"));
  CHECK(contains(error_text([&] { rec("a=1\na=2\n"); }), "line 2: duplicate key (got a)"));
  lirf::ConfigRecord r;
  CHECK(contains(error_text([&] { r.add("a=b", "1"); }), "no '=' or line break (got a=b)"));
  CHECK(contains(error_text([&] { r.add("a", "1\n2"); }), "the value of 'a' holds a line break"));
  CHECK(r.lines().empty());
  r.add("a", "x=y");  // '=' in a value reads back: the key ends at the first one
  CHECK(rec(r.text()).find("a") != nullptr);
  CHECK(*rec(r.text()).find("a") == "x=y");
}

TEST_CASE("CSV writer writes the header and round trip numbers and flushes every row") {
  TempDir dir("io_csv");
  const fs::path file = dir.path / "logs" / "run1" / "curve.csv";  // parents are created
  lirf::CsvWriter csv(file, {"step", "return", "success", "lr"});
  CHECK(read_text(file) == "step,return,success,lr\n");
  csv.row(0, -123.456789012345, 0.3f, 0.1);
  csv.row(std::int64_t{9007199254740993}, 1.0 / 3.0, 1e-300, std::numeric_limits<double>::quiet_NaN());
  const std::vector<double> v = {1, -0.0, std::numeric_limits<double>::infinity(), 2.5e10};
  csv.row(v);
  CHECK(csv.rows_written() == 3);
  // Read while the writer is still open: every row is already in the file.
  const std::string text = read_text(file);
  CHECK(text ==
        "step,return,success,lr\n"
        "0,-123.456789012345,0.3,0.1\n"
        "9007199254740993,0.3333333333333333,1e-300,nan\n"
        "1,-0,inf,2.5e+10\n");
  CHECK(std::strtod("0.3333333333333333", nullptr) == 1.0 / 3.0);
}

TEST_CASE("CSV column count mismatch is an error and keeps the written lines") {
  TempDir dir("io_csvcount");
  const fs::path file = dir.path / "c.csv";
  lirf::CsvWriter csv(file, {"a", "b", "c"});
  csv.row(1, 2, 3);
  csv.row(4.5, 5.5, 6.5);
  const std::string msg = error_text([&] { csv.row(7, 8); });
  CHECK(contains(msg, "expected 3"));
  CHECK(contains(msg, "got 2"));
  CHECK(contains(msg, file.string()));
  const std::vector<double> four = {1, 2, 3, 4};
  CHECK_THROWS_AS(csv.row(four), lirf::Error);
  CHECK(read_text(file) == "a,b,c\n1,2,3\n4.5,5.5,6.5\n");
  CHECK(csv.rows_written() == 2);
  csv.row(7, 8, 9);  // the writer is still usable
  CHECK(read_text(file) == "a,b,c\n1,2,3\n4.5,5.5,6.5\n7,8,9\n");
}

TEST_CASE("CSV header quotes names that need it and bad paths are errors naming them") {
  TempDir dir("io_csvpath");
  {
    lirf::CsvWriter csv(dir.path / "q.csv", {"plain", "with,comma", "say \"hi\""});
    CHECK(csv.columns() == 3);
  }
  CHECK(read_text(dir.path / "q.csv") == "plain,\"with,comma\",\"say \"\"hi\"\"\"\n");
  // The path is a directory.
  CHECK(contains(error_text([&] { lirf::CsvWriter csv(dir.path, {"a"}); }), dir.path.string()));
  // A parent is a regular file, so the directories cannot be created.
  write_bytes(dir.path / "file", {'x'});
  const fs::path under_file = dir.path / "file" / "sub" / "c.csv";
  CHECK(contains(error_text([&] { lirf::CsvWriter csv(under_file, {"a"}); }), under_file.string()));
  CHECK_THROWS_AS(lirf::CsvWriter(dir.path / "e.csv", {}), lirf::Error);
}

// ---- progress -----------------------------------------------------------------------------------

TEST_CASE("format_progress shows step total percent fields and eta") {
  CHECK(lirf::format_progress("train", 1234, 10000, {{"success", 0.30}, {"return", -123.4}}, 83.0) ==
        "[train] step 1234/10000 (12%) success=0.30 return=-123.4 eta 1m23s");
  CHECK(lirf::format_progress("sac", 9999, 10000) == "[sac] step 9999/10000 (99%)");  // floored
  CHECK(lirf::format_progress("sac", 10000, 10000, {}, 0.0) == "[sac] step 10000/10000 (100%) eta 0s");
  CHECK(lirf::format_progress("sac", 12, 0, {{"loss", 0.5}}) == "[sac] step 12 loss=0.50");
  CHECK(lirf::format_finish("sac", 10000, 10000, {{"success", 0.9}}, 100.0) ==
        "[sac] done step 10000/10000 (100%) success=0.90 elapsed 1m40s");
}

TEST_CASE("format_duration and format_field_value pick readable units") {
  CHECK(lirf::format_duration(0) == "0s");
  CHECK(lirf::format_duration(59.4) == "59s");
  CHECK(lirf::format_duration(59.6) == "1m00s");
  CHECK(lirf::format_duration(83) == "1m23s");
  CHECK(lirf::format_duration(3600) == "1h00m");
  CHECK(lirf::format_duration(7505) == "2h05m");
  CHECK(lirf::format_duration(90000) == "1d01h");
  CHECK(lirf::format_duration(-1) == "?");
  CHECK(lirf::format_duration(std::numeric_limits<double>::quiet_NaN()) == "?");
  CHECK(lirf::format_duration(1e300) == ">30y");

  CHECK(lirf::format_field_value(0.3) == "0.30");
  CHECK(lirf::format_field_value(-123.4) == "-123.4");
  CHECK(lirf::format_field_value(99.999) == "100.00");
  CHECK(lirf::format_field_value(1234567) == "1.23e+06");
  CHECK(lirf::format_field_value(0.0004) == "4.00e-04");
  CHECK(lirf::format_field_value(0) == "0.00");
  CHECK(lirf::format_field_value(-0.0) == "0.00");
  CHECK(lirf::format_field_value(std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(lirf::format_field_value(-std::numeric_limits<double>::infinity()) == "-inf");
}

TEST_CASE("Progress prints at most once per interval and finishes with the elapsed time") {
  double t = 10.0;
  std::ostringstream out;
  lirf::Progress p("train", 1000, out, [&] { return t; });
  t = 11.0;
  CHECK(p.update(0, {{"success", 0.0}}));  // the first update always prints; no rate yet
  t = 12.0;
  CHECK_FALSE(p.update(100));  // 1 s after the last line
  t = 13.0;
  CHECK(p.update(200, {{"success", 0.25}}));  // 2 s: 200 steps in 2 s, 800 to go -> 8 s
  t = 14.9;
  CHECK_FALSE(p.update(290));
  p.set_interval(0);
  CHECK(p.update(300));  // 300 steps in 3.9 s, 700 to go -> 9.1 s
  t = 110.0;
  p.finish({{"success", 0.9}});
  CHECK_FALSE(p.update(1000));  // nothing after finish
  p.finish();                   // and only one closing line
  CHECK(out.str() ==
        "[train] step 0/1000 (0%) success=0.00\n"
        "[train] step 200/1000 (20%) success=0.25 eta 8s\n"
        "[train] step 300/1000 (30%) eta 9s\n"
        "[train] done step 300/1000 (30%) success=0.90 elapsed 1m40s\n");
  CHECK(p.elapsed() == 100.0);
}

TEST_CASE("Progress rejects a non positive total and a bad interval") {
  std::ostringstream out;
  CHECK_THROWS_AS(lirf::Progress("x", 0, out), lirf::Error);
  lirf::Progress p("x", 10, out);
  CHECK_THROWS_AS(p.set_interval(-1), lirf::Error);
  CHECK_THROWS_AS(p.set_interval(std::numeric_limits<double>::infinity()), lirf::Error);
  CHECK(p.update(1));  // the real clock works too
  CHECK(contains(out.str(), "[x] step 1/10 (10%)"));
}

TEST_CASE("parse_number takes whole numbers of the asked type and names the option otherwise") {
  CHECK(lirf::parse_number<int>("2", "prog", "--threads") == 2);
  CHECK(lirf::parse_number<std::uint64_t>("18446744073709551615", "prog", "--seed") == 18446744073709551615ULL);
  CHECK(lirf::parse_number<double>("0.05", "prog", "--scale") == 0.05);
  CHECK(lirf::parse_number<long>("-3", "prog", "--steps") == -3);
  for (const char* bad : {"", "two", "2x", " 2", "1.5", "+"}) {
    CAPTURE(bad);
    const std::string text = error_text([&] { lirf::parse_number<int>(bad, "prog", "--threads"); });
    CHECK(contains(text, "prog: --threads needs an integer"));
  }
  CHECK(contains(error_text([&] { lirf::parse_number<double>("fast", "prog", "--scale"); }), "--scale needs a number"));
  CHECK(contains(error_text([&] { lirf::parse_number<int>("99999999999", "prog", "--threads"); }), "in range"));
  CHECK(contains(error_text([&] { lirf::parse_number<std::uint64_t>("-1", "prog", "--seed"); }), "(got -1)"));
}
