#pragma once
/// \file rsa/settings.hpp
/// An RSA spec string — `name` or `name:key=value,key=value` (e.g. `bvh:ct=1,ci=1,leaf=8`,
/// `grid:rule=woo,D=1`) — parsed into a name and settings, with typed getters for the RSA.
///
/// The RSA decides what is valid: its constructor reads each key it knows with a default
/// (get_double, get_int, get_choice), and check_unused() (called by rsa::build after the
/// constructor, or by the RSA itself) rejects keys nobody read. Every error names the spec:
/// `[rayprobe.rsa] 'grid:rule=wo': unknown value 'wo' for rule (expected regular, woo or
/// klimaszewski)`. Malformed specs and bad values throw parse_error. The getters record which keys
/// were read and the values used, so canonical() can give the RSA's full name with defaults.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../method/number.hpp"
#include "../probe/error.hpp"

namespace rayprobe::rsa {

/// A parsed RSA spec: the RSA's name and its key=value settings in the order given.
class settings {
 public:
  /// No name, no settings (every getter returns its default).
  settings() = default;
  /// Parses `spec`; parse_error on an empty name, a missing '=', an empty key or value, or a
  /// key given twice.
  explicit settings(std::string spec);

  /// The spec as given.
  const std::string& spec() const { return spec_; }
  /// The RSA name, the part before ':'.
  const std::string& name() const { return name_; }
  /// Whether key was given.
  bool has(const std::string& key) const { return find(key) != nullptr; }
  /// The keys given, in order.
  std::vector<std::string> keys() const;

  /// A finite number (default when absent); parse_error when not a number.
  double get_double(const std::string& key, double fallback) const;
  /// A finite number in [lo, hi] (default when absent); parse_error when out of range.
  double get_double(const std::string& key, double fallback, double lo, double hi) const;
  /// An integer (default when absent); parse_error when not an integer or outside int.
  int get_int(const std::string& key, int fallback) const;
  /// An integer in [lo, hi] (default when absent); parse_error when out of range.
  int get_int(const std::string& key, int fallback, int lo, int hi) const;
  /// One of `choices` (default when absent); parse_error naming the choices otherwise.
  std::string get_choice(const std::string& key, std::initializer_list<const char*> choices,
                         const std::string& fallback) const;

  /// parse_error naming every key given that no getter read, and the keys that were read.
  void check_unused() const;
  /// `rsa_name:key=value,...` over the keys read so far, in the order read, with the values used
  /// (defaults included), e.g. "bvh:ct=1,ci=1,leaf=8"; just rsa_name when none was read.
  std::string canonical(const std::string& rsa_name) const;
  /// Throws parse_error "[rayprobe.rsa] '<spec>': <message>".
  [[noreturn]] void fail(const std::string& message) const;

 private:
  struct entry {
    std::string key, value;
    mutable bool used = false;
  };
  const entry* find(const std::string& key) const;
  void note(const std::string& key, std::string value) const;
  static std::string trim(const std::string& s);

  std::string spec_, name_;
  std::vector<entry> entries_;
  mutable std::vector<std::pair<std::string, std::string>> read_;  // key, value used
};

inline std::string settings::trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  return s.substr(a, b - a);
}

inline settings::settings(std::string spec) : spec_(std::move(spec)) {
  const std::size_t colon = spec_.find(':');
  name_ = trim(spec_.substr(0, colon));
  if (name_.empty()) fail("expected an RSA name before ':'");
  if (colon == std::string::npos) return;
  const std::string rest = spec_.substr(colon + 1);
  if (trim(rest).empty()) fail("expected key=value after ':'");
  std::size_t start = 0;
  while (start <= rest.size()) {
    std::size_t comma = rest.find(',', start);
    if (comma == std::string::npos) comma = rest.size();
    const std::string item = rest.substr(start, comma - start);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) fail("expected key=value, got '" + trim(item) + "'");
    entry e{trim(item.substr(0, eq)), trim(item.substr(eq + 1))};
    if (e.key.empty()) fail("expected a key before '=' in '" + trim(item) + "'");
    if (e.value.empty()) fail("expected a value after '" + e.key + "='");
    if (find(e.key)) fail("key '" + e.key + "' given twice");
    entries_.push_back(std::move(e));
    start = comma + 1;
  }
}

inline std::vector<std::string> settings::keys() const {
  std::vector<std::string> k;
  for (const entry& e : entries_) k.push_back(e.key);
  return k;
}

inline const settings::entry* settings::find(const std::string& key) const {
  for (const entry& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

inline void settings::note(const std::string& key, std::string value) const {
  for (auto& kv : read_)
    if (kv.first == key) {
      kv.second = std::move(value);
      return;
    }
  read_.emplace_back(key, std::move(value));
}

inline void settings::fail(const std::string& message) const {
  RAYPROBE_THROW(rayprobe::parse_error("rayprobe.rsa", "'" + spec_ + "': " + message));
}

inline double settings::get_double(const std::string& key, double fallback) const {
  return get_double(key, fallback, -std::numeric_limits<double>::max(),
                    std::numeric_limits<double>::max());
}

inline double settings::get_double(const std::string& key, double fallback, double lo,
                                   double hi) const {
  const entry* e = find(key);
  double v = fallback;
  if (e) {
    e->used = true;
    const char* first = e->value.data();
    const char* last = first + e->value.size();
    if (*first == '+') ++first;
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last || !std::isfinite(v))
      fail("expected a number for " + key + ", got '" + e->value + "'");
    if (!(lo <= v && v <= hi))
      fail(key + " must be in [" + rayprobe::number::shortest(lo) + ", " +
           rayprobe::number::shortest(hi) + "], got " + e->value);
  }
  note(key, rayprobe::number::shortest(v));
  return v;
}

inline int settings::get_int(const std::string& key, int fallback) const {
  return get_int(key, fallback, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
}

inline int settings::get_int(const std::string& key, int fallback, int lo, int hi) const {
  const entry* e = find(key);
  int v = fallback;
  if (e) {
    e->used = true;
    const char* first = e->value.data();
    const char* last = first + e->value.size();
    if (*first == '+') ++first;
    long long w = 0;
    const auto r = std::from_chars(first, last, w);
    if (r.ec == std::errc::result_out_of_range ||
        (r.ec == std::errc() && r.ptr == last &&
         (w < std::numeric_limits<int>::min() || w > std::numeric_limits<int>::max())))
      fail(key + " is out of range, got " + e->value);
    if (r.ec != std::errc() || r.ptr != last)
      fail("expected an integer for " + key + ", got '" + e->value + "'");
    v = static_cast<int>(w);
    if (v < lo || v > hi)
      fail(key + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           e->value);
  }
  note(key, std::to_string(v));
  return v;
}

inline std::string settings::get_choice(const std::string& key,
                                        std::initializer_list<const char*> choices,
                                        const std::string& fallback) const {
  const entry* e = find(key);
  std::string v = fallback;
  if (e) {
    e->used = true;
    bool ok = false;
    for (const char* c : choices) ok = ok || e->value == c;
    if (!ok) {
      std::string list;
      std::size_t i = 0;
      for (const char* c : choices) {
        if (i > 0) list += i + 1 == choices.size() ? " or " : ", ";
        list += c;
        ++i;
      }
      fail("unknown value '" + e->value + "' for " + key + " (expected " + list + ")");
    }
    v = e->value;
  }
  note(key, v);
  return v;
}

inline void settings::check_unused() const {
  std::string bad;
  std::size_t n = 0;
  for (const entry& e : entries_)
    if (!e.used) {
      bad += (bad.empty() ? "'" : ", '") + e.key + "'";
      ++n;
    }
  if (n == 0) return;
  std::string known;
  for (const auto& kv : read_) known += (known.empty() ? "" : ", ") + kv.first;
  fail(std::string(n == 1 ? "unknown key " : "unknown keys ") + bad + " for " + name_ +
       (known.empty() ? " (it takes no settings)" : " (known: " + known + ")"));
}

inline std::string settings::canonical(const std::string& rsa_name) const {
  std::string s = rsa_name;
  for (std::size_t i = 0; i < read_.size(); ++i)
    s += (i == 0 ? ":" : ",") + read_[i].first + "=" + read_[i].second;
  return s;
}

}  // namespace rayprobe::rsa
