#pragma once
// write_text_file(path, text): a results file written atomically (a temporary in the same
// directory, fsync'ed and renamed over the target, as checkpoints are), so a reader sees the old
// file or the new one, never half of one, and every failure is a lirf::Error naming the path.
// read_text_file(path): the whole file, or lirf::Error.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <system_error>

#include "lirf/core/error.hpp"
#include "lirf/io/checkpoint.hpp"

namespace lirf {

inline void write_text_file(const std::filesystem::path& path, const std::string& text) {
  const std::string where = "write_text_file(" + path.string() + ")";
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw Error(where, "cannot create directory " + path.parent_path().string(), ec.message());
  }
  ckpt_detail::AtomicFile file(path, where);
  file.write(std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
  file.commit();
}

inline std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("read_text_file(" + path.string() + ")", "not a regular file", ec ? ec.message() : "");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("read_text_file(" + path.string() + ")", "cannot open for reading", "");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace lirf
