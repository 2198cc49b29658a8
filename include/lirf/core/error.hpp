#pragma once
// lirf::Error: every runtime misuse is reported as what went wrong, where, and the offending value.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace lirf {

class Error : public std::runtime_error {
 public:
  Error(std::string where, std::string what, std::string value)
      : std::runtime_error(where + ": " + what + (value.empty() ? "" : " (got " + value + ")")),
        where_(std::move(where)), what_(std::move(what)), value_(std::move(value)) {}
  const std::string& where() const noexcept { return where_; }
  const std::string& problem() const noexcept { return what_; }
  const std::string& value() const noexcept { return value_; }

 private:
  std::string where_, what_, value_;
};

template <class T>
std::string to_text(const T& v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

// Throws lirf::Error unless `ok`; `value` is printed as given.
template <class T>
void require(bool ok, const char* where, const char* what, const T& value) {
  if (!ok) throw Error(where, what, to_text(value));
}

inline void require_finite(double v, const char* where, const char* name) {
  if (!std::isfinite(v)) throw Error(where, std::string(name) + " must be finite", to_text(v));
}

}  // namespace lirf
