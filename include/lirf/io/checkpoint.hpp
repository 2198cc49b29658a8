#pragma once
// Versioned binary checkpoints: networks (flat parameter vectors), optimiser state and stage
// results of a multi-stage pipeline, so a run can resume from the last finished stage.
//
// Byte layout, format version 1. Every integer is little-endian and fixed width; floats are
// stored as their raw IEEE-754 bits (little-endian), so a round trip is bit-exact, NaN payloads
// and signed zeros included.
//
//   offset    size  field
//   0         8     magic "LIRFCKPT"
//   8         4     u32 format version (= 1)
//   12        4     u32 number of entries
//   16        8     u64 total file size in bytes, checksum included
//   24        ...   the entries, in the order they were put
//   size - 8  8     u64 FNV-1a 64 checksum of bytes [0, size - 8)
//
//   entry:
//     u32  name length n (1..255), then n bytes of name (no control characters)
//     u8   kind: 1 = f32 matrix, 2 = f64 matrix, 3 = f64 scalar, 4 = i64, 5 = string
//     f32/f64 matrix: u64 rows, u64 cols, then rows*cols elements in column-major order
//     scalar:         8 bytes, the bits of an IEEE-754 double
//     i64:            8 bytes, two's complement
//     string:         u64 length m, then m bytes (any bytes, NUL included)
//
// A file is written to a temporary <target>.tmp.<pid>.<n> in the target's directory, fsync'ed,
// and renamed over the target, so a reader sees either the old checkpoint or the new one, never
// a torn file. Temporaries left by writers that died before the rename are removed at the next
// write to the same target. The reader validates the whole file up front and bounds every
// length by the bytes that remain, so hostile or damaged input gives lirf::Error, never
// undefined behaviour. Reading a file, it refuses anything but a regular file before opening
// it (a FIFO would block), checks the header against the file's size, and verifies the
// checksum in a fixed-size buffer before it allocates the file's size (at most the machine's
// physical memory), so a file's apparent size alone never allocates.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/memory.hpp"

namespace lirf {

namespace ckpt_detail {

inline constexpr unsigned char kMagic[8] = {'L', 'I', 'R', 'F', 'C', 'K', 'P', 'T'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kChecksumSize = 8;
inline constexpr std::size_t kMaxNameLength = 255;

enum class Kind : std::uint8_t { f32_matrix = 1, f64_matrix = 2, scalar = 3, integer = 4, string = 5 };

inline const char* kind_name(Kind k) {
  switch (k) {
    case Kind::f32_matrix: return "float32 matrix";
    case Kind::f64_matrix: return "float64 matrix";
    case Kind::scalar: return "scalar";
    case Kind::integer: return "int64";
    case Kind::string: return "string";
  }
  return "unknown";
}

inline constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
inline constexpr std::uint64_t kFnvPrime = 1099511628211ull;

// FNV-1a 64. Each step h -> (h ^ b) * prime is a bijection of h, so any single changed byte
// always changes the result. `h` lets the checksum continue over several buffers.
inline std::uint64_t fnv1a64(std::span<const unsigned char> bytes, std::uint64_t h = kFnvOffset) {
  for (unsigned char b : bytes) h = (h ^ b) * kFnvPrime;
  return h;
}

// Byte order is spelled out shift by shift, so the format does not depend on the host.
template <class U>
void put_le(std::vector<unsigned char>& out, U v) {
  static_assert(std::is_unsigned_v<U>);
  for (std::size_t i = 0; i < sizeof(U); ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

template <class U>
U get_le(const unsigned char* p) {
  static_assert(std::is_unsigned_v<U>);
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | (static_cast<U>(p[i]) << (8 * i)));
  return v;
}

// The unsigned integer with the bits of a float or double.
template <class S>
using bits_t = std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t>;

template <class S>
inline constexpr bool is_stored_scalar = std::is_same_v<S, float> || std::is_same_v<S, double>;

template <class S>
constexpr Kind matrix_kind() {
  return std::is_same_v<S, float> ? Kind::f32_matrix : Kind::f64_matrix;
}

inline std::string errno_text(int err) { return std::error_code(err, std::system_category()).message(); }

// Names end up in error messages and logs, so control characters (newlines) are refused.
inline void check_name(const std::string& name, const std::string& where) {
  if (name.empty()) throw Error(where, "entry name must not be empty", "");
  if (name.size() > kMaxNameLength)
    throw Error(where, "entry name longer than " + std::to_string(kMaxNameLength) + " bytes",
                std::to_string(name.size()));
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f) throw Error(where, "entry name contains a control character", name);
}

// What a path that is not a regular file is, for the error message.
inline const char* file_type_text(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

// A decimal number as std::to_string writes it (digits only, no sign, no leading zero), or
// -1: the sweep of stale temporaries accepts nothing a writer could not have produced.
inline long long canonical_decimal(std::string_view s, long long max) {
  if (s.empty() || (s.size() > 1 && s[0] == '0')) return -1;
  long long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return -1;
    v = v * 10 + (c - '0');  // v <= max < 2^32 before this step: no overflow
    if (v > max) return -1;
  }
  return v;
}

// Up to n bytes at `offset`; fewer only at the end of the file.
inline std::size_t read_at(int fd, std::uint64_t offset, unsigned char* buf, std::size_t n, const std::string& where) {
  std::size_t got = 0;
  while (got < n) {
    const ::ssize_t k = ::pread(fd, buf + got, n - got, static_cast<off_t>(offset + got));
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) throw Error(where, "cannot read", errno_text(errno));
    if (k == 0) break;
    got += static_cast<std::size_t>(k);
  }
  return got;
}

inline std::string shape_text(std::int64_t rows, std::int64_t cols) {
  auto dim = [](std::int64_t d) { return d == Eigen::Dynamic ? std::string("?") : std::to_string(d); };
  return dim(rows) + "x" + dim(cols);
}

// Writes a temporary next to `target` and renames it over the target on commit(); if commit()
// is never reached the destructor removes the temporary, so failures leave no debris.
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& target, std::string where = {})
      : where_(where.empty() ? "CheckpointWriter::write(" + target.string() + ")" : std::move(where)), target_(target) {
    if (target_.filename().empty()) throw Error(where_, "path has no file name", target_.string());
    sweep_stale_temporaries();
    // Same directory as the target: rename is atomic only within one file system.
    static std::atomic<unsigned> counter{0};
    for (int attempt = 0; attempt < 100; ++attempt) {
      temp_ = target_;
      temp_.replace_filename(target_.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                             std::to_string(counter++));
      // O_EXCL: never truncate a file we did not create (a stale temp, or a concurrent writer's).
      fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd_ >= 0) return;
      if (errno != EEXIST) break;
    }
    throw Error(where_, "cannot create temporary file " + temp_.string(), errno_text(errno));
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(temp_, ec);
    }
  }

  void write(std::span<const unsigned char> bytes) {
    const unsigned char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
      const ::ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw Error(where_, "cannot write " + temp_.string(), errno_text(n < 0 ? errno : EIO));
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }

  void commit() {
    // The data must be on disk before the rename makes it visible under the target's name.
    if (::fsync(fd_) != 0) throw Error(where_, "cannot fsync " + temp_.string(), errno_text(errno));
    const int fd = std::exchange(fd_, -1);
    if (::close(fd) != 0) throw Error(where_, "cannot close " + temp_.string(), errno_text(errno));
    std::error_code ec;
    std::filesystem::rename(temp_, target_, ec);
    if (ec) throw Error(where_, "cannot rename " + temp_.string() + " over the target", ec.message());
    committed_ = true;
    // Syncing the directory makes the rename itself durable. Best effort: some file systems
    // refuse fsync on directories, and the new file is already complete either way.
    const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : ".";
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }

 private:
  // A write killed between creating its temporary and the rename (kill -9, a crash, power loss)
  // leaves <target>.tmp.<pid>.<n>, up to a checkpoint's size, that nothing else removes. Those
  // of dead writers go here: exact names only (as the constructor spells them), regular files
  // only (never a symlink's target), and only where kill(pid, 0) fails with ESRCH, so no live
  // process's temporary (this one's included) is touched; a PID reused since counts as alive
  // and its temporary waits for a later write. Best effort: a failure to list or remove never
  // fails the write. (kill() sees this PID namespace: writers in another container sharing the
  // directory are not told apart.)
  void sweep_stale_temporaries() const {
    namespace fs = std::filesystem;
    const fs::path dir = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
    const std::string prefix = target_.filename().string() + ".tmp.";
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string_view rest = std::string_view(name).substr(prefix.size());
      const std::size_t dot = rest.find('.');
      if (dot == std::string_view::npos) continue;
      const long long pid = canonical_decimal(rest.substr(0, dot), std::numeric_limits<pid_t>::max());
      const long long n = canonical_decimal(rest.substr(dot + 1), std::numeric_limits<unsigned>::max());
      if (pid <= 0 || n < 0) continue;  // pid 0 would mean "my process group" to kill()
      std::error_code sec;
      if (fs::symlink_status(it->path(), sec).type() != fs::file_type::regular || sec) continue;
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
      fs::remove(it->path(), sec);
    }
  }

  std::string where_;
  std::filesystem::path target_, temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Reads forward through [pos, end) and refuses to step past `end`.
struct Cursor {
  const unsigned char* data;
  std::size_t pos, end;
  const std::string& where;

  std::size_t left() const { return end - pos; }
  void need(std::size_t n, const std::string& field) const {
    if (n > left())
      throw Error(where, "truncated at offset " + std::to_string(pos) + " reading " + field,
                  std::to_string(left()) + " bytes left, " + std::to_string(n) + " needed");
  }
  template <class U>
  U read(const std::string& field) {
    need(sizeof(U), field);
    const U v = get_le<U>(data + pos);
    pos += sizeof(U);
    return v;
  }
};

}  // namespace ckpt_detail

// Collects named entries in memory and writes them as one checkpoint file. Each put copies the
// values at that moment, so a network may keep training after it was put.
class CheckpointWriter {
 public:
  // A float or double matrix, vector or expression of any size.
  template <class D>
  void put(std::string name, const Eigen::DenseBase<D>& m) {
    using S = typename D::Scalar;
    static_assert(ckpt_detail::is_stored_scalar<S>, "checkpoints store float and double matrices only");
    const auto& v = m.derived().eval();  // one evaluation even if `m` is an expression
    std::vector<unsigned char> e = begin_entry(name, ckpt_detail::matrix_kind<S>());
    ckpt_detail::put_le<std::uint64_t>(e, static_cast<std::uint64_t>(v.rows()));
    ckpt_detail::put_le<std::uint64_t>(e, static_cast<std::uint64_t>(v.cols()));
    e.reserve(e.size() + static_cast<std::size_t>(v.size()) * sizeof(S));
    // size() == 0 first: a 0 x huge matrix must not spin through empty columns.
    for (Eigen::Index j = 0; v.size() != 0 && j < v.cols(); ++j)
      for (Eigen::Index i = 0; i < v.rows(); ++i)
        ckpt_detail::put_le(e, std::bit_cast<ckpt_detail::bits_t<S>>(static_cast<S>(v.coeff(i, j))));
    commit(std::move(name), e);
  }
  void put_scalar(std::string name, double v) {
    std::vector<unsigned char> e = begin_entry(name, ckpt_detail::Kind::scalar);
    ckpt_detail::put_le(e, std::bit_cast<std::uint64_t>(v));
    commit(std::move(name), e);
  }
  void put_int(std::string name, std::int64_t v) {
    std::vector<unsigned char> e = begin_entry(name, ckpt_detail::Kind::integer);
    ckpt_detail::put_le(e, static_cast<std::uint64_t>(v));
    commit(std::move(name), e);
  }
  void put_string(std::string name, const std::string& v) {
    std::vector<unsigned char> e = begin_entry(name, ckpt_detail::Kind::string);
    ckpt_detail::put_le<std::uint64_t>(e, v.size());
    e.insert(e.end(), v.begin(), v.end());
    commit(std::move(name), e);
  }

  bool has(const std::string& name) const { return names_.count(name) != 0; }
  std::size_t size() const { return names_.size(); }

  // The complete file contents, as write() puts them on disk.
  std::vector<unsigned char> bytes() const {
    std::vector<unsigned char> out = header();
    out.insert(out.end(), body_.begin(), body_.end());
    ckpt_detail::put_le(out, ckpt_detail::fnv1a64(out));
    return out;
  }

  // Atomic: on success `path` holds the new checkpoint; on any failure (lirf::Error naming the
  // path) whatever was at `path` before is untouched and no temporary file is left behind.
  void write(const std::filesystem::path& path) const {
    // Header, body and checksum go out in pieces so the body is not copied once more.
    const std::vector<unsigned char> head = header();
    std::vector<unsigned char> tail;
    ckpt_detail::put_le(tail, ckpt_detail::fnv1a64(body_, ckpt_detail::fnv1a64(head)));
    ckpt_detail::AtomicFile file(path);
    file.write(head);
    file.write(body_);
    file.write(tail);
    file.commit();
  }

 private:
  // Validates the name before any bytes exist, so a refused put changes nothing.
  std::vector<unsigned char> begin_entry(const std::string& name, ckpt_detail::Kind kind) const {
    const std::string where = "CheckpointWriter::put";
    ckpt_detail::check_name(name, where);
    if (has(name)) throw Error(where, "duplicate entry name", name);
    if (names_.size() >= std::numeric_limits<std::uint32_t>::max()) throw Error(where, "too many entries", name);
    std::vector<unsigned char> e;
    e.reserve(4 + name.size() + 1 + 16);  // name, kind and the fixed fields that follow
    ckpt_detail::put_le<std::uint32_t>(e, static_cast<std::uint32_t>(name.size()));
    e.insert(e.end(), name.begin(), name.end());
    e.push_back(static_cast<unsigned char>(kind));
    return e;
  }
  void commit(std::string name, const std::vector<unsigned char>& entry) {
    body_.insert(body_.end(), entry.begin(), entry.end());
    names_.insert(std::move(name));
  }
  std::vector<unsigned char> header() const {
    std::vector<unsigned char> h(std::begin(ckpt_detail::kMagic), std::end(ckpt_detail::kMagic));
    ckpt_detail::put_le(h, ckpt_detail::kVersion);
    ckpt_detail::put_le<std::uint32_t>(h, static_cast<std::uint32_t>(names_.size()));
    ckpt_detail::put_le<std::uint64_t>(h, ckpt_detail::kHeaderSize + body_.size() + ckpt_detail::kChecksumSize);
    return h;
  }

  std::vector<unsigned char> body_;
  std::set<std::string, std::less<>> names_;
};

// Reads a whole checkpoint and validates it in the constructor; the getters then only check
// that the caller asks for what is stored (kind, dtype, shape).
class CheckpointReader {
 public:
  explicit CheckpointReader(const std::filesystem::path& path)
      : CheckpointReader(read_file(path), "checkpoint " + path.string()) {}

  // The same validation over bytes in memory; `origin` names them in error messages.
  static CheckpointReader from_bytes(std::vector<unsigned char> bytes, std::string origin = "<memory>") {
    return CheckpointReader(std::move(bytes), "checkpoint " + origin);
  }

  bool has(const std::string& name) const { return index_.count(name) != 0; }
  // "checkpoint <path>": what this reader's errors begin with, for callers that check what
  // they read (a non-finite parameter, an empty set) and report it the same way.
  const std::string& where() const { return where_; }
  // Entry names in the order they were written.
  std::vector<std::string> names() const { return order_; }
  // Stored rows and cols of a matrix entry.
  std::pair<Eigen::Index, Eigen::Index> shape(const std::string& name) const {
    const Entry& e = matrix_entry(name);
    return {e.rows, e.cols};
  }

  // Resizes `out` to the stored shape. A fixed dimension must equal the stored one and the
  // dtype must match exactly: silently narrowing a double to a float would hide a bug.
  template <class D>
  void get(const std::string& name, Eigen::PlainObjectBase<D>& out) const {
    using S = typename D::Scalar;
    static_assert(ckpt_detail::is_stored_scalar<S>, "checkpoints store float and double matrices only");
    const Entry& e = typed_matrix_entry<S>(name);
    constexpr Eigen::Index R = D::RowsAtCompileTime, C = D::ColsAtCompileTime;
    constexpr Eigen::Index MR = D::MaxRowsAtCompileTime, MC = D::MaxColsAtCompileTime;
    const bool fits = (R == Eigen::Dynamic || R == e.rows) && (C == Eigen::Dynamic || C == e.cols) &&
                      (MR == Eigen::Dynamic || e.rows <= MR) && (MC == Eigen::Dynamic || e.cols <= MC);
    if (!fits) shape_error(name, ckpt_detail::shape_text(R, C), e);
    out.resize(e.rows, e.cols);
    decode(e, out);
  }
  template <class M>
    requires std::is_base_of_v<Eigen::PlainObjectBase<M>, M>
  M get(const std::string& name) const {
    M m;
    get(name, m);
    return m;
  }

  // Fills an existing buffer in place (a Map over parameters, a Ref, a block); its shape must
  // be exactly the stored one because it cannot be resized.
  template <class D>
  void get_into(const std::string& name, Eigen::DenseBase<D>& out) const {
    using S = typename D::Scalar;
    static_assert(ckpt_detail::is_stored_scalar<S>, "checkpoints store float and double matrices only");
    const Entry& e = typed_matrix_entry<S>(name);
    if (out.rows() != e.rows || out.cols() != e.cols) shape_error(name, ckpt_detail::shape_text(out.rows(), out.cols()), e);
    decode(e, out);
  }
  // For temporaries such as `params.segment(k, n)` or `Eigen::Map<...>(ptr, n)`.
  template <class D>
  void get_into(const std::string& name, Eigen::DenseBase<D>&& out) const {
    get_into(name, out);
  }

  double get_scalar(const std::string& name) const {
    return std::bit_cast<double>(ckpt_detail::get_le<std::uint64_t>(at(entry(name, ckpt_detail::Kind::scalar))));
  }
  std::int64_t get_int(const std::string& name) const {
    return static_cast<std::int64_t>(ckpt_detail::get_le<std::uint64_t>(at(entry(name, ckpt_detail::Kind::integer))));
  }
  // The same, refused unless in [min, max]: for counters and positions a resume relies on
  // (a negative update count, a ring position past its capacity).
  std::int64_t get_int(const std::string& name, std::int64_t min, std::int64_t max) const {
    const std::int64_t v = get_int(name);
    if (v < min || v > max)
      throw Error(where_, "entry '" + name + "' must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]",
                  std::to_string(v));
    return v;
  }
  std::string get_string(const std::string& name) const {
    const Entry& e = entry(name, ckpt_detail::Kind::string);
    const unsigned char* p = at(e);
    return std::string(p, p + e.size);
  }

 private:
  struct Entry {
    ckpt_detail::Kind kind = ckpt_detail::Kind::scalar;
    Eigen::Index rows = 0, cols = 0;  // matrices only
    std::size_t offset = 0, size = 0;  // where the payload (elements, value, characters) starts
  };

  CheckpointReader(std::vector<unsigned char> bytes, std::string where)
      : where_(std::move(where)), data_(std::move(bytes)) {
    parse();
  }

  // Reads a checkpoint file without ever allocating for a size it was only told about: the type
  // is checked before any open (opening a FIFO blocks until a writer comes), the header against
  // the file's size, that size against the machine's memory, and the checksum in a fixed-size
  // buffer; only a file that passes all four is read whole, and parse() then checks every byte
  // of what was read (the file may have changed in between).
  static std::vector<unsigned char> read_file(const std::filesystem::path& path) {
    using namespace ckpt_detail;
    const std::string where = "checkpoint " + path.string();
    struct ::stat st {};
    if (::stat(path.c_str(), &st) != 0) throw Error(where, "cannot open", errno_text(errno));
    if (!S_ISREG(st.st_mode)) throw Error(where, std::string("not a regular file (") + file_type_text(st.st_mode) + ")", "");
    // O_NONBLOCK: should the path have become a FIFO since, open() returns at once and fstat
    // refuses it; on a regular file the flag changes nothing.
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw Error(where, "cannot open", errno_text(errno));
    struct Closer {
      int fd;
      ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) throw Error(where, "cannot stat", errno_text(errno));
    if (!S_ISREG(st.st_mode)) throw Error(where, std::string("not a regular file (") + file_type_text(st.st_mode) + ")", "");
    const auto size = static_cast<std::uint64_t>(st.st_size);

    unsigned char head[kHeaderSize] = {};
    const std::size_t head_size = read_at(fd, 0, head, static_cast<std::size_t>(std::min<std::uint64_t>(size, kHeaderSize)), where);
    check_header(head, head_size, head_size < kHeaderSize ? head_size : size, where);  // a short read: as truncated
    if (size > physical_memory_bytes())
      throw Error(where, "the file is " + std::to_string(size) + " bytes, more than this machine's memory of " +
                             std::to_string(physical_memory_bytes()) + " bytes",
                  "");
    const std::uint64_t body_end = size - kChecksumSize;
    {
      std::vector<unsigned char> chunk(static_cast<std::size_t>(std::min<std::uint64_t>(body_end, std::uint64_t{1} << 16)));
      std::uint64_t h = kFnvOffset, at = 0;
      while (at < body_end) {
        const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(chunk.size(), body_end - at));
        const std::size_t got = read_at(fd, at, chunk.data(), want, where);
        if (got == 0) break;  // the file shrank meanwhile: parse() reports the truncation
        h = fnv1a64(std::span(chunk.data(), got), h);
        at += got;
      }
      unsigned char tail[kChecksumSize] = {};
      if (at == body_end && read_at(fd, body_end, tail, kChecksumSize, where) == kChecksumSize)
        check_checksum(get_le<std::uint64_t>(tail), h, where);
    }
    std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
    bytes.resize(read_at(fd, 0, bytes.data(), bytes.size(), where));
    return bytes;
  }

  // The fixed header: magic, version and the recorded size against `size`, the bytes there are.
  // `head` holds the first `available` = min(size, kHeaderSize) of them. Shared by the file
  // reader (before anything is allocated) and parse(), so both say the same.
  static void check_header(const unsigned char* head, std::size_t available, std::uint64_t size, const std::string& where) {
    using namespace ckpt_detail;
    auto truncated = [&](const char* field) {
      return Error(where, "truncated at offset " + std::to_string(size) + " reading " + field, std::to_string(size) + " bytes");
    };
    if (!std::equal(head, head + std::min(available, sizeof kMagic), std::begin(kMagic)))
      throw Error(where, "not a lirf checkpoint (bad magic bytes)", "");
    if (available < sizeof kMagic) throw truncated("the magic bytes");
    if (available < 12) throw truncated("the format version");
    const std::uint32_t version = get_le<std::uint32_t>(head + 8);
    if (version != kVersion)
      throw Error(where, "unsupported format version, expected " + std::to_string(kVersion), std::to_string(version));
    if (available < kHeaderSize) throw truncated("the header");
    const std::uint64_t declared = get_le<std::uint64_t>(head + 16);
    if (declared < kHeaderSize + kChecksumSize) throw Error(where, "corrupt header: impossible file size", std::to_string(declared));
    if (size < declared)
      throw Error(where, "truncated at offset " + std::to_string(size) + ", the header says " + std::to_string(declared) + " bytes",
                  std::to_string(size) + " bytes");
    if (size > declared)
      throw Error(where, "trailing bytes after offset " + std::to_string(declared), std::to_string(size) + " bytes");
  }

  static void check_checksum(std::uint64_t stored, std::uint64_t computed, const std::string& where) {
    if (stored != computed)
      throw Error(where, "checksum mismatch, the file is corrupt: stored " + hex(stored) + ", computed " + hex(computed), "");
  }

  // Order matters for useful messages: a file from another format version is reported as such
  // even though its checksum or sizes may mean something else; truncation is told apart from
  // corruption by the size recorded in the header.
  void parse() {
    using namespace ckpt_detail;
    const std::size_t size = data_.size();
    check_header(data_.data(), std::min(size, kHeaderSize), size, where_);
    const std::size_t body_end = size - kChecksumSize;
    check_checksum(get_le<std::uint64_t>(data_.data() + body_end), fnv1a64(std::span(data_.data(), body_end)), where_);

    // The checksum only proves the bytes are as written; a hostile file can still carry a
    // valid checksum, so every length below is checked against what remains.
    const std::uint32_t count = get_le<std::uint32_t>(data_.data() + 12);
    Cursor c{data_.data(), kHeaderSize, body_end, where_};
    for (std::uint32_t k = 0; k < count; ++k) parse_entry(c, k);
    if (c.pos != body_end)
      throw Error(where_, "corrupt: bytes after the last entry at offset " + std::to_string(c.pos),
                  std::to_string(body_end - c.pos) + " bytes");
  }

  void parse_entry(ckpt_detail::Cursor& c, std::uint32_t k) {
    using namespace ckpt_detail;
    const std::string which = "entry " + std::to_string(k);
    const std::uint32_t name_length = c.read<std::uint32_t>(which + " name length");
    if (name_length == 0 || name_length > kMaxNameLength)
      throw Error(where_, "corrupt: " + which + " has an impossible name length", std::to_string(name_length));
    c.need(name_length, which + " name");
    std::string name(data_.data() + c.pos, data_.data() + c.pos + name_length);
    c.pos += name_length;
    check_name(name, where_);
    const std::string field = "entry '" + name + "'";
    const auto kind = static_cast<Kind>(c.read<std::uint8_t>(field + " kind"));
    Entry e;
    e.kind = kind;
    switch (kind) {
      case Kind::f32_matrix:
      case Kind::f64_matrix: {
        const std::uint64_t rows = c.read<std::uint64_t>(field + " rows");
        const std::uint64_t cols = c.read<std::uint64_t>(field + " cols");
        const std::uint64_t limit = static_cast<std::uint64_t>(std::numeric_limits<Eigen::Index>::max());
        if (rows > limit || cols > limit)
          throw Error(where_, "corrupt: " + field + " has an impossible shape", std::to_string(rows) + "x" + std::to_string(cols));
        const std::size_t elem = kind == Kind::f32_matrix ? 4 : 8;
        // rows * cols * elem <= left, written with divisions so it cannot overflow.
        const std::uint64_t max_elems = c.left() / elem;
        if (rows != 0 && cols != 0 && (rows > max_elems || cols > max_elems / rows))
          throw Error(where_, "truncated at offset " + std::to_string(c.pos) + " reading " + field + " elements",
                      std::to_string(rows) + "x" + std::to_string(cols));
        e.rows = static_cast<Eigen::Index>(rows);
        e.cols = static_cast<Eigen::Index>(cols);
        e.size = static_cast<std::size_t>(rows * cols) * elem;
        break;
      }
      case Kind::scalar:
      case Kind::integer: e.size = 8; break;
      case Kind::string: {
        const std::uint64_t length = c.read<std::uint64_t>(field + " length");
        if (length > c.left())
          throw Error(where_, "truncated at offset " + std::to_string(c.pos) + " reading " + field + " characters",
                      std::to_string(length) + " bytes");
        e.size = static_cast<std::size_t>(length);
        break;
      }
      default:
        throw Error(where_, "corrupt: " + field + " has an unknown kind", std::to_string(static_cast<int>(kind)));
    }
    c.need(e.size, field);
    e.offset = c.pos;
    c.pos += e.size;
    if (!index_.emplace(name, e).second) throw Error(where_, "corrupt: duplicate entry name", name);
    order_.push_back(std::move(name));
  }

  static std::string hex(std::uint64_t v) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string s = "0x";
    for (int shift = 60; shift >= 0; shift -= 4) s += digits[(v >> shift) & 0xf];
    return s;
  }

  const Entry& find(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) throw Error(where_, "no entry named '" + name + "'", "");
    return it->second;
  }
  const Entry& entry(const std::string& name, ckpt_detail::Kind kind) const {
    const Entry& e = find(name);
    if (e.kind != kind)
      throw Error(where_, "entry '" + name + "' is not a " + ckpt_detail::kind_name(kind), ckpt_detail::kind_name(e.kind));
    return e;
  }
  const Entry& matrix_entry(const std::string& name) const {
    const Entry& e = find(name);
    if (e.kind != ckpt_detail::Kind::f32_matrix && e.kind != ckpt_detail::Kind::f64_matrix)
      throw Error(where_, "entry '" + name + "' is not a matrix", ckpt_detail::kind_name(e.kind));
    return e;
  }
  template <class S>
  const Entry& typed_matrix_entry(const std::string& name) const {
    const Entry& e = matrix_entry(name);
    if (e.kind != ckpt_detail::matrix_kind<S>())
      throw Error(where_, "entry '" + name + "' dtype mismatch, expected a " + ckpt_detail::kind_name(ckpt_detail::matrix_kind<S>()),
                  ckpt_detail::kind_name(e.kind));
    return e;
  }
  [[noreturn]] void shape_error(const std::string& name, const std::string& expected, const Entry& e) const {
    throw Error(where_, "entry '" + name + "' shape mismatch, expected " + expected + ", stored " +
                            ckpt_detail::shape_text(e.rows, e.cols),
                "");
  }

  const unsigned char* at(const Entry& e) const { return data_.data() + e.offset; }

  // Element (i, j) is at index j * rows + i of the column-major payload; going through
  // coeffRef keeps row-major, strided and mapped destinations correct.
  template <class D>
  void decode(const Entry& e, Eigen::DenseBase<D>& out) const {
    using S = typename D::Scalar;
    const unsigned char* p = at(e);
    if (e.size == 0) return;  // a 0 x huge matrix must not spin through empty columns
    for (Eigen::Index j = 0; j < e.cols; ++j)
      for (Eigen::Index i = 0; i < e.rows; ++i, p += sizeof(S))
        out.coeffRef(i, j) = std::bit_cast<S>(ckpt_detail::get_le<ckpt_detail::bits_t<S>>(p));
  }

  std::string where_;
  std::vector<unsigned char> data_;
  std::map<std::string, Entry, std::less<>> index_;
  std::vector<std::string> order_;
};

}  // namespace lirf
