#pragma once
// CsvWriter: learning curves and per-episode logs as CSV. Each row is flushed as soon as it is
// written, so a run that crashes still leaves its curve up to the last row.
//
// Numbers are printed with std::to_chars in the shortest form that reads back to the same
// value (so a float 0.3f is "0.3" and a double 0.1 is "0.1"), independent of the C locale;
// integers are printed exactly. Non-finite values appear as nan, inf and -inf.
#include <cerrno>
#include <charconv>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"

namespace lirf {

// truncate starts the file afresh; append continues a file whose header row is this one (a
// resumed run's curves), or starts it if there is none.
enum class CsvMode { truncate, append };

class CsvWriter {
 public:
  // Creates the parent directories and opens `path`: truncated, or for appending after a
  // header that must be exactly this one (else lirf::Error, the file untouched).
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns, CsvMode mode = CsvMode::truncate)
      : where_("CsvWriter(" + path.string() + ")"), path_(path), columns_(columns.size()) {
    if (columns.empty()) throw Error(where_, "needs at least one column", "0");
    if (path.has_parent_path()) {
      std::error_code ec;
      std::filesystem::create_directories(path.parent_path(), ec);
      if (ec) throw Error(where_, "cannot create directory " + path.parent_path().string(), ec.message());
    }
    std::string line;
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (k) line += ',';
      append_field(line, columns[k]);
    }
    bool has_header = false;
    if (mode == CsvMode::append) {
      std::ifstream in(path, std::ios::binary);
      std::string first;
      if (in && std::getline(in, first)) {
        if (first != line) throw Error(where_, "cannot append: its header is not " + line, first);
        has_header = true;
      }
    }
    errno = 0;
    out_.open(path, std::ios::out | std::ios::binary | (mode == CsvMode::append ? std::ios::app : std::ios::trunc));
    if (!out_.is_open())
      throw Error(where_, "cannot open for writing", errno ? std::error_code(errno, std::system_category()).message() : "");
    if (!has_header) emit(line);
  }

  void row(std::span<const double> values) {
    check_count(values.size());
    std::string line;
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (k) line += ',';
      append_number(line, values[k]);
    }
    emit(line);
    ++rows_;
  }

  // Any mix of integers and floating-point values; each keeps its own exact representation.
  template <class... T>
    requires(sizeof...(T) > 0 && (std::is_arithmetic_v<T> && ...))
  void row(T... values) {
    check_count(sizeof...(T));
    std::string line;
    bool first = true;
    ((line += first ? "" : ",", first = false, append_number(line, values)), ...);
    emit(line);
    ++rows_;
  }

  std::size_t columns() const noexcept { return columns_; }
  // Data rows written so far, the header not counted.
  std::size_t rows_written() const noexcept { return rows_; }
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  // The whole row is checked and formatted before anything is written, so a refused row
  // leaves the file exactly as it was.
  void check_count(std::size_t n) const {
    if (n != columns_)
      throw Error(where_, "row has the wrong number of values, expected " + std::to_string(columns_), std::to_string(n));
  }

  void emit(std::string& line) {
    line += '\n';
    out_.write(line.data(), static_cast<std::streamsize>(line.size()));
    out_.flush();
    if (!out_) throw Error(where_, "write failed", "");
  }

  // RFC 4180: a field with a comma, quote or line break is quoted, inner quotes doubled.
  static void append_field(std::string& line, const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) {
      line += s;
      return;
    }
    line += '"';
    for (char c : s) {
      if (c == '"') line += '"';
      line += c;
    }
    line += '"';
  }

  template <class T>
  static void append_number(std::string& line, T v) {
    char buf[64];
    std::to_chars_result r;
    if constexpr (std::is_same_v<T, bool>)
      r = std::to_chars(buf, buf + sizeof buf, static_cast<int>(v));
    else
      r = std::to_chars(buf, buf + sizeof buf, v);
    line.append(buf, r.ptr);
  }

  std::string where_;
  std::filesystem::path path_;
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::ofstream out_;
};

}  // namespace lirf
