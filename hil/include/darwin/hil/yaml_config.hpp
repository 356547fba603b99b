#pragma once
// The one way the project reads its YAML files (darwin-walk's configuration, darwin-sim's faults file,
// scenarios and servo map): unknown and duplicate keys are errors, values are read typed and checked
// against a range, and every problem is one line
//
//     FILE:LINE:COLUMN: 'key.path': what is wrong
//
// (LINE and COLUMN count from 1 and point at the offending key or value; the key path is left out when
// the problem is the whole document). Library darwin_yaml_config; see hil/README.md for why it lives here.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace darwin::hil::yaml {

// One line, as above.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The accepted interval of a number, for the check and for the message ("must be in [0, 1]",
// "must be > 0", "must be in (0, 0.1]").
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_most(double hi) { return {-std::numeric_limits<double>::infinity(), hi, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range above_up_to(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]

  bool contains(double v) const;
  // "> 0", ">= 0", "<= 5", "in [0, 1]", "in (0, 0.1]"; empty for any().
  std::string describe() const;
};

// A number as the messages print it: up to 10 significant digits, no trailing zeros ("0.1", "60000",
// "1000000000", "1e-09").
std::string format_number(double v);

// The text of a file; Error "PATH: cannot open file (REASON)" when it cannot be read.
std::string read_file(const std::string& path);
// Parses `text` (`name` is the file name the messages use). An empty document is a null node. A syntax
// error is Error "NAME:LINE:COLUMN: YAML syntax error: ...".
YAML::Node parse(const std::string& text, const std::string& name);
// read_file + parse.
YAML::Node load_file(const std::string& path);

// Typed, checked reads from the nodes of one file. Every failure throws Error naming the file, the
// node's line and column and the key path given by the caller ("pushes[0].time", "" for the root).
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  // "FILE:LINE:COLUMN" of the node, or "FILE" when the node has no position (missing, built in code).
  std::string where(const YAML::Node& node) const;
  [[noreturn]] void fail(const YAML::Node& node, std::string_view path, std::string_view what) const;

  void require_map(const YAML::Node& node, std::string_view path) const;  // "expected a mapping (key: value)"
  // "expected a list of WHAT" unless a sequence (of `size` entries, when given).
  void require_sequence(const YAML::Node& node, std::string_view path, std::string_view what,
                        std::size_t size = kAnySize) const;
  // A mapping whose keys are plain names, each one of `allowed` and none twice: a typo never passes
  // silently. Unknown key: "'PATH.KEY': unknown key (allowed: a, b, c)".
  void check_keys(const YAML::Node& node, std::string_view path, std::initializer_list<std::string_view> allowed) const;
  // The value of `key` in the mapping `node`; "'PATH': missing required key 'KEY'" when absent or null.
  YAML::Node required(const YAML::Node& node, std::string_view path, const std::string& key) const;

  // A finite number within `range`: "expected a number, got 'x'", "must be in [0, 1], got 1.5".
  double number(const YAML::Node& node, std::string_view path, const Range& range = {}) const;
  // A whole number in [lo, hi] (YAML integers, hex included, or a number with no fraction such as 64.0).
  long long integer(const YAML::Node& node, std::string_view path,
                    long long lo = std::numeric_limits<long long>::min(),
                    long long hi = std::numeric_limits<long long>::max()) const;
  // Decimal digits only, the whole 64-bit range (seeds).
  std::uint64_t unsigned_integer(const YAML::Node& node, std::string_view path) const;
  bool boolean(const YAML::Node& node, std::string_view path) const;  // YAML booleans: true/false, yes/no, on/off
  std::string string(const YAML::Node& node, std::string_view path) const;
  // One of `names`; returns its index. "expected one of a, b, c, got 'x'".
  std::size_t choice(const YAML::Node& node, std::string_view path, std::initializer_list<std::string_view> names) const;
  // A list of exactly N numbers, each within `range`; `what` describes the list in the message
  // ("[x, y, z]"); the entries' paths are PATH[i].
  template <std::size_t N>
  std::array<double, N> numbers(const YAML::Node& node, std::string_view path, const Range& range = {},
                                std::string_view what = {}) const {
    require_sequence(node, path, what.empty() ? std::to_string(N) + " numbers" : std::string(what), N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(node[i], index(path, i), range);
    return out;
  }
  std::array<double, 3> vec3(const YAML::Node& node, std::string_view path, const Range& range = {}) const {
    return numbers<3>(node, path, range, "3 numbers [x, y, z]");
  }

  // Reads a mapping key by key: the handler of each key present is called with its value and its path;
  // a key without a handler is an unknown key (as check_keys). An absent node reads nothing.
  using Handler = std::function<void(const YAML::Node& value, const std::string& path)>;
  void section(const YAML::Node& node, std::string_view path,
               const std::vector<std::pair<std::string, Handler>>& keys) const;

  static std::string join(std::string_view path, std::string_view key);  // "a.b", "b" for an empty path
  static std::string index(std::string_view path, std::size_t i);        // "a[3]"

  // yaml-cpp's own exceptions (a conversion it refuses, ...) as one of ours, with this file's name.
  Error convert(const YAML::Exception& e) const;

  static constexpr std::size_t kAnySize = static_cast<std::size_t>(-1);

 private:
  std::string file_;
};

}  // namespace darwin::hil::yaml
