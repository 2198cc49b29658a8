#pragma once
// set_config_field: one field of a configuration set by its record key, from text, so that a
// program can take `--set lirf_task.train_freq=2` for any field of any config without a flag of
// its own:
//
//   lirf::set_config_field(cfg, "lirf_task.train_freq", "2", "--set");
//
// The keys are exactly those a ConfigRecord writes for the config (io/config_record.hpp): the
// names its visit_fields lists, nested configs joined by '.'. Values are read as the record
// writes them: integers in decimal, floating point as std::from_chars reads it (1e-3, nan),
// bools as true/false, enums by their enum_name(), an empty std::optional as `none`. So a line
// of a checkpoint's record, or of `--show-config`, can be given back as it is.
//
// Everything else is a lirf::Error naming `where`, the key and the text: a key the config does
// not have (with the keys that end in the same field name, if any), a value the field's type
// cannot take, a key that names a whole group of fields, and a field under an optional config
// that is empty (what an empty one stands for is the config's own rule, so it is not guessed
// here). Ranges are not checked here: the config's validate(), which every pipeline and agent
// runs on construction, refuses a value out of range with the field named.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/io/config_record.hpp"
#include "lirf/io/parse.hpp"

namespace lirf {

namespace setting_detail {

template <class T> struct optional_of {
  using type = void;
};
template <class T> struct optional_of<std::optional<T>> {
  using type = T;
};

// What one walk of a config has found: whether the key was set, and each nested config met so
// far with its key, so that a config visited twice under two keys is known for an alias.
// (BasicLirfPipelineConfig visits `lirf_task` as stage 4's config, which is `task` itself when
// lirf_task is empty: setting lirf_task.batch_size there would change stage 1 as well.)
struct Walk {
  struct Group {
    const void* address;
    const void* type;
    std::string key;
  };
  bool done = false;
  std::vector<Group> groups;
};
// One address per type, to tell a nested config from the first field of the same address.
template <class T> inline constexpr char type_tag = 0;

// Walks the config as ConfigRecord's Recorder does, and assigns the one field whose key is
// `key`. visit_fields hands out const references, so the field is reached through const_cast:
// the walk starts from a config the caller passed as non-const, so every field it reaches is a
// non-const object, and writing it is well defined.
struct Setter {
  std::string_view key, text;
  const std::string& where;
  std::string prefix;
  Walk& walk;

  template <class T>
  void operator()(const char* name, const T& value) const {
    visit(name, value);
  }
  // A field's tag (SameResults, or the pipeline's Stage) does not matter to a setting.
  template <class T, class Tag>
  void operator()(const char* name, const T& value, Tag) const {
    visit(name, value);
  }

  template <class T>
  void visit(const char* name, const T& value) const {
    if (walk.done) return;
    const std::string k = prefix.empty() ? std::string(name) : prefix + "." + name;
    const bool inside = key.size() > k.size() && key.starts_with(k) && key[k.size()] == '.';
    if constexpr (VisitsFields<T>) {
      const void* address = &value;
      const void* type = &type_tag<T>;
      for (const Walk::Group& g : walk.groups)
        if (g.address == address && g.type == type && (inside || k == key))
          throw Error(where,
                      "'" + k + "' is not a config of its own here: it stands for '" + g.key + "' (set " + g.key +
                          ".<field>, which changes both)",
                      std::string(key));
      walk.groups.push_back({address, type, k});
    }
    if (k == key) {
      assign(k, const_cast<T&>(value));
      walk.done = true;
    } else if (inside) {
      descend(k, const_cast<T&>(value));
    }
  }

  template <class T>
  void descend(const std::string& k, T& value) const {
    if constexpr (record_detail::is_optional<T>::value) {
      using Inner = typename optional_of<T>::type;
      if constexpr (VisitsFields<Inner>) {
        if (!value)
          throw Error(where, "'" + k + "' is none here, so its fields cannot be set (set '" + k +
                                 "' in the program's config first)",
                      std::string(key));
        value->visit_fields(Setter{key, text, where, k, walk});
      }
    } else if constexpr (VisitsFields<T>) {
      value.visit_fields(Setter{key, text, where, k, walk});
    }
  }

  template <class T>
  void assign(const std::string& k, T& field) const {
    if constexpr (std::is_same_v<T, bool>) {
      if (text == "true") field = true;
      else if (text == "false") field = false;
      else throw Error(where, k + " needs true or false", std::string(text));
    } else if constexpr (std::is_arithmetic_v<T>) {
      field = parse_number<T>(text, where, k);
    } else if constexpr (record_detail::NamedEnum<T>) {
      // Scoped enums have a fixed underlying type, so every value of it is a valid T; the
      // names are found by trying the first few, as the bundled enums have a handful each. An
      // unscoped enum without a fixed type has no such guarantee, so it is refused.
      static_assert(!std::is_convertible_v<T, std::underlying_type_t<T>>,
                    "a config field of an enum type with enum_name() must be a scoped enum (enum class) to be "
                    "settable by name (lirf/io/config_setting.hpp)");
      std::string names;
      for (int i = 0; i < 64; ++i) {
        const T candidate = static_cast<T>(i);
        const std::string_view n = enum_name(candidate);
        if (n == "?") continue;
        if (n == text) {
          field = candidate;
          return;
        }
        if (!names.empty()) names += '|';
        names += n;
      }
      throw Error(where, k + " needs one of " + names, std::string(text));
    } else if constexpr (std::is_enum_v<T>) {
      field = static_cast<T>(parse_number<std::underlying_type_t<T>>(text, where, k));
    } else if constexpr (record_detail::is_optional<T>::value) {
      using Inner = typename optional_of<T>::type;
      if (text == "none") {
        field.reset();
      } else if constexpr (VisitsFields<Inner>) {
        throw Error(where, "'" + k + "' is a group of settings: set one of its fields (" + k + ".<field>), or none",
                    std::string(text));
      } else {
        Inner v{};
        assign(k, v);
        field = v;
      }
    } else if constexpr (VisitsFields<T>) {
      throw Error(where, "'" + k + "' is a group of settings: set one of its fields (" + k + ".<field>)",
                  std::string(text));
    } else {
      static_assert(VisitsFields<T>, "a settable field must be arithmetic, an enum, a std::optional of one, or a "
                                     "config with visit_fields (lirf/core/fields.hpp)");
    }
  }
};

// ConfigRecord's Recorder for a visit whose fields may carry any tag.
struct AnyTagRecorder {
  ConfigRecord& record;
  template <class T>
  void operator()(const char* name, const T& value) const {
    record_detail::Recorder{record, ""}(name, value);
  }
  template <class T>
  void operator()(const char*, const T&, SameResults) const {}
  template <class T, class Tag>
  void operator()(const char* name, const T& value, Tag) const {
    (*this)(name, value);
  }
};

}  // namespace setting_detail

// Lists every field of `config` as ConfigRecord writes it, whatever tags its visit passes (a
// pipeline's fields carry their Stage), with the fields tagged same_results left out.
template <VisitsFields Config>
ConfigRecord config_record(const Config& config) {
  ConfigRecord r;
  config.visit_fields(setting_detail::AnyTagRecorder{r});
  return r;
}

// Sets the field of `config` at `key` from `text` (see the header). `config` is a config with
// visit_fields (lirf/core/fields.hpp).
template <VisitsFields Config>
void set_config_field(Config& config, std::string_view key, std::string_view text, const std::string& where) {
  setting_detail::Walk walk;
  config.visit_fields(setting_detail::Setter{key, text, where, "", walk});
  if (walk.done) return;
  // Not found: name the keys that end in the same field, so that `batch_size` points at
  // task.batch_size, probe.batch_size, ...
  const std::size_t dot = key.rfind('.');
  const std::string_view field = dot == std::string_view::npos ? key : key.substr(dot + 1);
  std::string similar;
  const ConfigRecord record = config_record(config);
  for (const ConfigRecord::Line& l : record.lines()) {
    const std::size_t d = l.key.rfind('.');
    if (std::string_view(l.key).substr(d == std::string::npos ? 0 : d + 1) == field) {
      if (!similar.empty()) similar += ", ";
      similar += l.key;
    }
  }
  std::string problem = "no setting '";
  problem += key;
  problem += similar.empty() ? std::string("' (--show-config lists them)") : "'; did you mean " + similar + "?";
  throw Error(where, problem, std::string(text));
}

// "key=value" split at its first '='; lirf::Error naming `where` if there is none or the key is
// empty.
inline std::pair<std::string, std::string> split_setting(std::string_view setting, const std::string& where) {
  const std::size_t eq = setting.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw Error(where, "a setting is key=value (e.g. lirf_task.train_freq=2)", std::string(setting));
  return {std::string(setting.substr(0, eq)), std::string(setting.substr(eq + 1))};
}

}  // namespace lirf
