#pragma once
// ConfigRecord: a configuration written down as text, one `key=value` line per field, so that a
// checkpoint can say what produced it and a resumed run can be compared with it field by field:
//
//   lirf_version=0.1.0
//   seed=1
//   vice.classifier.lr=3e-04
//   vice.reward=logit
//   task.batch_size=256
//
// Keys are the field names the configs' visit_fields lists (core/fields.hpp), nested configs
// joined by '.'; a std::optional config that is empty is `key=none`. Values are written so that
// equal values give equal text and different ones different text: integers in decimal, bools as
// true/false, floating point in the shortest form that reads back to the same bits (3e-04, nan,
// -0), enums by their enum_name() where one is declared next to the enum, else as integers.
// Fields tagged same_results are left out.
#include <charconv>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"

namespace lirf {

class ConfigRecord {
 public:
  struct Line {
    std::string key, value;
    bool operator==(const Line&) const = default;
  };
  // The first field in which two records differ: its key and its value in each ("absent" where
  // a record lacks the key).
  struct Difference {
    std::string key, here, there;
  };

  // Appends key=value. Keys must be unique and hold no '=' or line break, values no line break;
  // anything else would not read back as written.
  void add(std::string key, std::string value) {
    const char* w = "ConfigRecord::add";
    if (key.empty() || key.find_first_of("=\n\r") != std::string::npos)
      throw Error(w, "a key must be non-empty and hold no '=' or line break", key);
    if (value.find_first_of("\n\r") != std::string::npos)
      throw Error(w, "the value of '" + key + "' holds a line break", value);
    if (find(key) != nullptr) throw Error(w, "duplicate key", key);
    lines_.push_back({std::move(key), std::move(value)});
  }

  // Appends `value` under `key` as the header says: a field of one of the recorded types, or
  // a config, whose fields then go under key.<field> (or their own names if key is empty).
  template <class T>
  void add_value(const std::string& key, const T& value);

  const std::vector<Line>& lines() const { return lines_; }
  const std::string* find(std::string_view key) const {
    for (const Line& l : lines_)
      if (l.key == key) return &l.value;
    return nullptr;
  }

  // The lines, each ended by '\n'.
  std::string text() const {
    std::string t;
    for (const Line& l : lines_) t += l.key + "=" + l.value + "\n";
    return t;
  }

  // Reads text() back; lirf::Error(where, ...) naming the line for anything text() never writes.
  static ConfigRecord parse(std::string_view text, const std::string& where) {
    ConfigRecord r;
    std::size_t at = 0, line = 1;
    while (at < text.size()) {
      const std::size_t end = text.find('\n', at);
      if (end == std::string_view::npos)
        throw Error(where, "configuration record: line " + std::to_string(line) + " is not ended by a line break",
                    std::string(text.substr(at)));
      const std::string_view l = text.substr(at, end - at);
      const std::size_t eq = l.find('=');
      if (eq == std::string_view::npos || eq == 0)
        throw Error(where, "configuration record: line " + std::to_string(line) + " is not key=value", std::string(l));
      try {
        r.add(std::string(l.substr(0, eq)), std::string(l.substr(eq + 1)));
      } catch (const Error& e) {
        throw Error(where, "configuration record: line " + std::to_string(line) + ": " + e.problem(), e.value());
      }
      at = end + 1;
      ++line;
    }
    return r;
  }

  // A field at a value that means what the field's absence means: a setting added later, at
  // the value every run before it had, or one removed, at the value it had in every run that did
  // not use it. `field` is the key's last component (after the last '.'), so it matches the
  // field under every config that holds it.
  struct Neutral {
    std::string_view field, value;
  };

  // The first line of `here`, in its order, whose key is missing from `there` or has another
  // value there; then the first key of `there` that `here` lacks. A line that one record lacks
  // and the other holds at a `neutral` value is no difference. Nothing if they agree.
  static std::optional<Difference> first_difference(const ConfigRecord& here, const ConfigRecord& there,
                                                    std::span<const Neutral> neutral = {}) {
    auto is_neutral = [&](const Line& l) {
      const std::size_t dot = l.key.rfind('.');
      const std::string_view field = dot == std::string::npos ? std::string_view(l.key) : std::string_view(l.key).substr(dot + 1);
      for (const Neutral& n : neutral)
        if (n.field == field && n.value == l.value) return true;
      return false;
    };
    for (const Line& l : here.lines_) {
      const std::string* v = there.find(l.key);
      if (v == nullptr && is_neutral(l)) continue;
      if (v == nullptr) return Difference{l.key, l.value, "absent"};
      if (*v != l.value) return Difference{l.key, l.value, *v};
    }
    for (const Line& l : there.lines_)
      if (here.find(l.key) == nullptr && !is_neutral(l)) return Difference{l.key, "absent", l.value};
    return std::nullopt;
  }

 private:
  std::vector<Line> lines_;
};

namespace record_detail {

template <class T>
std::string chars_text(T v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) throw Error("ConfigRecord", "a value does not fit its text buffer", "");
  return std::string(buf, end);
}

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { enum_name(e) } -> std::convertible_to<std::string_view>;
};

template <class T> struct is_optional : std::false_type {};
template <class T> struct is_optional<std::optional<T>> : std::true_type {};

// Records each field of a config it visits, recursing into nested configs.
struct Recorder {
  ConfigRecord& record;
  std::string prefix;

  template <class T>
  void operator()(const char* name, const T& value) const {
    add(key(name), value);
  }
  template <class T>
  void operator()(const char*, const T&, SameResults) const {}

  std::string key(const char* name) const { return prefix.empty() ? std::string(name) : prefix + "." + name; }

  template <class T>
  void add(const std::string& k, const T& value) const {
    if constexpr (std::is_same_v<T, bool>) {
      record.add(k, value ? "true" : "false");
    } else if constexpr (std::is_arithmetic_v<T>) {
      record.add(k, chars_text(value));
    } else if constexpr (NamedEnum<T>) {
      record.add(k, std::string(enum_name(value)));
    } else if constexpr (std::is_enum_v<T>) {
      record.add(k, chars_text(static_cast<std::underlying_type_t<T>>(value)));
    } else if constexpr (is_optional<T>::value) {
      if (value) add(k, *value);
      else record.add(k, "none");
    } else if constexpr (VisitsFields<T>) {
      value.visit_fields(Recorder{record, k});
    } else {
      static_assert(VisitsFields<T>, "a recorded field must be arithmetic, an enum, a std::optional of one, or a "
                                     "config with visit_fields (lirf/core/fields.hpp)");
    }
  }
};

}  // namespace record_detail

template <class T>
void ConfigRecord::add_value(const std::string& key, const T& value) {
  record_detail::Recorder{*this, key}.add(key, value);
}

}  // namespace lirf
