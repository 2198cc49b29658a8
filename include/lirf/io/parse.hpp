#pragma once
// Command-line numbers for examples and benchmarks: the whole text must be one number of the
// type asked for, else lirf::Error naming the option and what was given (std::stoi would stop at
// the first bad character, or throw a std exception that says neither).
#include <charconv>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "lirf/core/error.hpp"

namespace lirf {

template <class T>
  requires std::is_arithmetic_v<T>
T parse_number(std::string_view text, const std::string& where, const std::string& option) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || stop != end)
    throw Error(where, option + " needs " + (std::is_integral_v<T> ? "an integer" : "a number") +
                           (ec == std::errc::result_out_of_range ? " in range" : ""),
                std::string(text));
  return value;
}

}  // namespace lirf
