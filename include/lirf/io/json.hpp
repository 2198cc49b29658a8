#pragma once
// JsonValue and parse_json(text, where): a small reader for the JSON lirf itself writes
// (results.json, times.json), so that a program can read run directories back without a
// dependency. It takes all of RFC 8259 except that numbers are read as doubles and \u escapes
// outside ASCII are kept as the escape text; a malformed document is a lirf::Error naming
// `where` and the byte offset.
//
//   const JsonValue j = parse_json(read_text_file(dir / "results.json"), "results.json");
//   double lirf = j["success"]["lirf"].number_or(NAN);   // null and absent members read as NaN
#include <charconv>
#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "lirf/core/error.hpp"

namespace lirf {

class JsonValue {
 public:
  enum class Kind { null, boolean, number, string, array, object };

  JsonValue() = default;
  static JsonValue make_bool(bool b) { JsonValue v; v.kind_ = Kind::boolean; v.number_ = b ? 1 : 0; return v; }
  static JsonValue make_number(double d) { JsonValue v; v.kind_ = Kind::number; v.number_ = d; return v; }
  static JsonValue make_string(std::string s) { JsonValue v; v.kind_ = Kind::string; v.text_ = std::move(s); return v; }
  static JsonValue make_array() { JsonValue v; v.kind_ = Kind::array; return v; }
  static JsonValue make_object() { JsonValue v; v.kind_ = Kind::object; return v; }

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::null; }
  bool is_number() const { return kind_ == Kind::number; }

  // The number, or `fallback` for anything else (null above all: a method that was not run).
  double number_or(double fallback) const { return kind_ == Kind::number ? number_ : fallback; }
  // On a temporary (j["list"].items() in a range-for) these return the contents themselves, so
  // that nothing refers into a value that is gone.
  const std::string& text() const& { return text_; }
  std::string text() && { return std::move(text_); }
  const std::vector<JsonValue>& items() const& { return items_; }
  std::vector<JsonValue> items() && { return std::move(items_); }
  const std::map<std::string, JsonValue>& members() const& { return members_; }
  std::map<std::string, JsonValue> members() && { return std::move(members_); }

  // A member of an object, copied; a null value when absent or when this is not an object, so
  // that a chain of lookups on an older file reads as "not there" rather than failing. (A copy,
  // not a reference to a shared null: the documents read here are a few kilobytes.)
  JsonValue operator[](const std::string& key) const {
    const auto it = members_.find(key);
    return it == members_.end() ? JsonValue() : it->second;
  }

  void push(JsonValue v) { items_.push_back(std::move(v)); }
  void set(std::string key, JsonValue v) { members_[std::move(key)] = std::move(v); }

 private:
  Kind kind_ = Kind::null;
  double number_ = 0;
  std::string text_;
  std::vector<JsonValue> items_;
  std::map<std::string, JsonValue> members_;
};

namespace json_detail {
class Reader {
 public:
  Reader(std::string_view text, std::string where) : s_(text), where_(std::move(where)) {}

  JsonValue document() {
    JsonValue v = value(0);
    skip_space();
    if (i_ != s_.size()) fail("text after the document");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(where_, "not valid JSON: " + what + " at byte " + std::to_string(i_),
                std::string(s_.substr(i_, std::min<std::size_t>(20, s_.size() - i_))));
  }
  void skip_space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool take(char c) {
    skip_space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!take(c)) fail(std::string("expected '") + c + "'");
  }
  bool word(std::string_view w) {
    if (s_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }

  JsonValue value(int depth) {
    if (depth > 64) fail("nested too deeply");
    skip_space();
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') return JsonValue::make_string(string());
    if (word("null")) return {};
    if (word("true")) return JsonValue::make_bool(true);
    if (word("false")) return JsonValue::make_bool(false);
    return JsonValue::make_number(number());
  }
  JsonValue object(int depth) {
    JsonValue v = JsonValue::make_object();
    expect('{');
    if (take('}')) return v;
    do {
      skip_space();
      if (i_ >= s_.size() || s_[i_] != '"') fail("expected a member name");
      std::string key = string();
      expect(':');
      v.set(std::move(key), value(depth + 1));
    } while (take(','));
    expect('}');
    return v;
  }
  JsonValue array(int depth) {
    JsonValue v = JsonValue::make_array();
    expect('[');
    if (take(']')) return v;
    do v.push(value(depth + 1));
    while (take(','));
    expect(']');
    return v;
  }
  std::string string() {
    ++i_;  // the opening quote
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character in a string");
      if (c == '\\') {
        if (i_ >= s_.size()) fail("unexpected end in an escape");
        c = s_[i_++];
        switch (c) {
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case 'r': out += '\r'; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'u': {
            if (i_ + 4 > s_.size()) fail("a short \\u escape");
            unsigned code = 0;
            const auto r = std::from_chars(s_.data() + i_, s_.data() + i_ + 4, code, 16);
            if (r.ec != std::errc() || r.ptr != s_.data() + i_ + 4) fail("a bad \\u escape");
            if (code < 0x80) out += static_cast<char>(code);
            else out += "\\u" + std::string(s_.substr(i_, 4));
            i_ += 4;
            break;
          }
          case '"': case '\\': case '/': out += c; break;
          default: fail("an unknown escape");
        }
      } else {
        out += c;
      }
    }
    if (i_ >= s_.size()) fail("an unterminated string");
    ++i_;
    return out;
  }
  double number() {
    const std::size_t start = i_;
    while (i_ < s_.size() && std::string_view("+-0123456789.eE").find(s_[i_]) != std::string_view::npos) ++i_;
    double d = 0;
    const auto r = std::from_chars(s_.data() + start, s_.data() + i_, d);
    if (start == i_ || r.ec != std::errc() || r.ptr != s_.data() + i_) {
      i_ = start;
      fail("expected a value");
    }
    return d;
  }

  std::string_view s_;
  std::string where_;
  std::size_t i_ = 0;
};
}  // namespace json_detail

inline JsonValue parse_json(std::string_view text, const std::string& where) {
  return json_detail::Reader(text, where).document();
}

}  // namespace lirf
