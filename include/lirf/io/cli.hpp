#pragma once
// CommandLine: the one option parser of lirf's programs. Options are declared with their
// target variable, a range or a set of choices, and a line of help; parse() then fills them in
// and refuses anything else with a lirf::Error that names the option and the text given:
//
//   lirf::CommandLine cli("door_locking", "LIRF on the bundled door");
//   cli.option("--seed", seed, "the pipeline's seed", lirf::at_least<std::uint64_t>(0));
//   cli.option("--scale", scale, "multiply every training budget", lirf::within(1e-6, 100.0));
//   cli.flag("--fresh", fresh, "ignore an existing checkpoint");
//   if (!cli.parse(argc, argv)) return 0;  // --help was asked for and printed
//
// Written here rather than taken from a library (Debian has CLI11): the programs need about a
// dozen options each, the error must be a lirf::Error like every other bad input, and a
// header-only library should not make its users install a parser to build its examples.
//
// run_program(name, body) is every program's main: it turns any exception into one line on
// stderr that names the program, and a non-zero exit status.
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lirf/core/error.hpp"
#include "lirf/io/parse.hpp"

namespace lirf {

// The values an option accepts, inclusive at both ends.
template <class T>
struct Range {
  T lo, hi;
};
template <class T>
Range<T> within(T lo, T hi) {
  return {lo, hi};
}
template <class T>
Range<T> at_least(T lo) {
  return {lo, std::numeric_limits<T>::max()};
}

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

  // A number in [range.lo, range.hi]; NaN and infinities are refused for floating types.
  template <class T>
    requires std::is_arithmetic_v<T> && (!std::is_same_v<T, bool>)
  void option(std::string name, T& target, std::string help, Range<T> range) {
    if (range.lo > range.hi) throw Error(program_, "option " + name + " has an empty range", "");
    const std::string shown = range_text(range);
    add(std::move(name), "N", std::move(help) + " (default " + to_text(target) + ", " + shown + ")",
        [this, &target, range, shown](const std::string& opt, const std::string& text) {
          const T v = parse_number<T>(text, program_, opt);
          if constexpr (std::is_floating_point_v<T>)
            if (!std::isfinite(v)) throw Error(program_, opt + " must be finite", text);
          if (v < range.lo || v > range.hi) throw Error(program_, opt + " must be in " + shown, text);
          target = v;
        });
  }

  // A number that is unset unless given.
  template <class T>
    requires std::is_arithmetic_v<T> && (!std::is_same_v<T, bool>)
  void option(std::string name, std::optional<T>& target, std::string help, Range<T> range) {
    if (range.lo > range.hi) throw Error(program_, "option " + name + " has an empty range", "");
    const std::string shown = range_text(range);
    add(std::move(name), "N", std::move(help) + " (" + shown + ")",
        [this, &target, range, shown](const std::string& opt, const std::string& text) {
          const T v = parse_number<T>(text, program_, opt);
          if constexpr (std::is_floating_point_v<T>)
            if (!std::isfinite(v)) throw Error(program_, opt + " must be finite", text);
          if (v < range.lo || v > range.hi) throw Error(program_, opt + " must be in " + shown, text);
          target = v;
        });
  }

  // Any text; `nonempty` refuses "".
  void option(std::string name, std::string& target, std::string help, bool nonempty = true) {
    add(std::move(name), "TEXT", std::move(help) + (target.empty() ? "" : " (default " + target + ")"),
        [this, &target, nonempty](const std::string& opt, const std::string& text) {
          if (nonempty && text.empty()) throw Error(program_, opt + " must not be empty", "''");
          target = text;
        });
  }

  // Text that may be given more than once: each occurrence is appended to `target`, in order.
  void repeated(std::string name, std::string metavar, std::vector<std::string>& target, std::string help) {
    if (metavar.empty()) throw Error(program_, "option " + name + " needs a metavar", "");
    add(std::move(name), std::move(metavar), std::move(help) + " (may be given more than once)",
        [&target](const std::string&, const std::string& text) { target.push_back(text); });
  }

  // One of named values, e.g. {{"least", IrfVerdict::least}, {"final", IrfVerdict::final_frame}}.
  template <class T>
  void choice(std::string name, T& target, std::vector<std::pair<std::string, T>> values, std::string help) {
    std::string names;
    std::string current;
    for (const auto& [n, v] : values) {
      names += (names.empty() ? "" : "|") + n;
      if (v == target) current = n;
    }
    add(std::move(name), names, std::move(help) + (current.empty() ? "" : " (default " + current + ")"),
        [this, &target, values, names](const std::string& opt, const std::string& text) {
          for (const auto& [n, v] : values)
            if (n == text) {
              target = v;
              return;
            }
          throw Error(program_, opt + " needs one of " + names, text);
        });
  }

  // A switch without a value: present sets it to true.
  void flag(std::string name, bool& target, std::string help) {
    add(std::move(name), "", std::move(help), [&target](const std::string&, const std::string&) { target = true; });
  }

  // Fills the declared targets from argv. Returns false if --help was given (the usage is then
  // printed on stdout and nothing else is parsed); throws lirf::Error on anything it does not
  // know or cannot take. An option given twice keeps its last value, but for a repeated() one.
  bool parse(int argc, const char* const* argv) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::fputs(usage().c_str(), stdout);
        return false;
      }
      const Entry* e = find(a);
      if (e == nullptr) throw Error(program_, "unknown option (--help lists them)", a);
      if (e->metavar.empty()) {
        e->set(a, "");
      } else {
        if (i + 1 >= argc) throw Error(program_, a + " needs a value", "");
        e->set(a, argv[++i]);
      }
    }
    return true;
  }
  bool parse(int argc, char** argv) { return parse(argc, const_cast<const char* const*>(argv)); }

  std::string usage() const {
    std::string u = program_ + ": " + summary_ + "\n\nusage: " + program_ + " [options]\n\n";
    for (const Entry& e : entries_) {
      std::string head = "  " + e.name + (e.metavar.empty() ? "" : " " + e.metavar);
      if (head.size() < 28) head.resize(28, ' ');
      else head += "\n" + std::string(28, ' ');
      u += head + e.help + "\n";
    }
    return u + "  --help                    this text\n";
  }

  const std::string& program() const { return program_; }

 private:
  // "[lo, hi]", built by appending: g++ 12 at -O3 warns falsely (-Wrestrict, GCC bug 105329)
  // on "literal" + std::string&& once this is inlined into a program's main.
  template <class T>
  static std::string range_text(const Range<T>& range) {
    std::string s = "[";
    s += to_text(range.lo);
    s += ", ";
    s += to_text(range.hi);
    s += ']';
    return s;
  }

  struct Entry {
    std::string name, metavar, help;
    std::function<void(const std::string&, const std::string&)> set;
  };
  void add(std::string name, std::string metavar, std::string help,
           std::function<void(const std::string&, const std::string&)> set) {
    if (name.size() < 3 || name.rfind("--", 0) != 0) throw Error(program_, "an option name starts with --", name);
    if (find(name) != nullptr) throw Error(program_, "option declared twice", name);
    entries_.push_back({std::move(name), std::move(metavar), std::move(help), std::move(set)});
  }
  const Entry* find(const std::string& name) const {
    for (const Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }

  std::string program_, summary_;
  std::vector<Entry> entries_;
};

// A program's main: runs body() and turns every exception into one line on stderr, naming the
// program, with exit status 1. A lirf::Error thrown by the program itself already starts with
// its name and is printed as it is.
template <class Body>
  requires std::is_invocable_r_v<int, Body&>
int run_program(const std::string& name, Body&& body) noexcept {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "%s%s\n", e.where() == name ? "" : (name + ": ").c_str(), e.what());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory (a budget or size too large for this machine?)\n", name.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", name.c_str());
  }
  return 1;
}

}  // namespace lirf
