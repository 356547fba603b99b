#include "darwin/hil/yaml_config.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace darwin::hil::yaml {

namespace {

std::string position(const std::string& file, const YAML::Mark& m) {
  if (m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// Text from the file (a key, a value, yaml-cpp's message quoting one) inside a message: line breaks
// and other control characters as escapes, so that the message stays one line.
std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7F) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xF];
    } else {
      out += c;
    }
  }
  return out;
}

std::string list(std::initializer_list<std::string_view> names) {
  std::string out;
  for (const auto n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace

bool Range::contains(double v) const {
  const bool above_lo = lo_open ? v > lo : v >= lo;
  const bool below_hi = hi_open ? v < hi : v <= hi;
  return above_lo && below_hi;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + format_number(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + format_number(hi);
  return {};
}

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot open file (it is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path + ": cannot read file (" + std::strerror(errno) + ")");
  return ss.str();
}

YAML::Node parse(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(position(name, e.mark) + ": YAML syntax error: " + printable(e.msg));
  }
}

YAML::Node load_file(const std::string& path) { return parse(read_file(path), path); }

std::string Reader::where(const YAML::Node& node) const {
  if (!node.IsDefined()) return file_;
  return position(file_, node.Mark());
}

void Reader::fail(const YAML::Node& node, std::string_view path, std::string_view what) const {
  std::string msg = where(node) + ": ";
  if (!path.empty()) msg += "'" + printable(path) + "': ";
  msg += printable(what);
  throw Error(msg);
}

void Reader::require_map(const YAML::Node& node, std::string_view path) const {
  if (!node.IsMap()) fail(node, path, "expected a mapping (key: value)");
}

void Reader::require_sequence(const YAML::Node& node, std::string_view path, std::string_view what,
                              std::size_t size) const {
  if (!node.IsSequence() || (size != kAnySize && node.size() != size)) fail(node, path, "expected a list of " + std::string(what));
}

void Reader::check_keys(const YAML::Node& node, std::string_view path, std::initializer_list<std::string_view> allowed) const {
  require_map(node, path);
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) fail(kv.first, path, "a key must be a plain name");
    const std::string& key = kv.first.Scalar();
    bool known = false;
    for (const auto a : allowed) known = known || key == a;
    if (!known) fail(kv.first, join(path, key), "unknown key (allowed: " + list(allowed) + ")");
    for (const auto& s : seen)
      if (s == key) fail(kv.first, join(path, key), "duplicate key");
    seen.push_back(key);
  }
}

YAML::Node Reader::required(const YAML::Node& node, std::string_view path, const std::string& key) const {
  const YAML::Node child = node[key];
  if (!child.IsDefined() || child.IsNull()) fail(node, path, "missing required key '" + key + "'");
  return child;
}

double Reader::number(const YAML::Node& node, std::string_view path, const Range& range) const {
  if (!node.IsScalar()) fail(node, path, "expected a number");
  double v = 0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, path, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
  if (!range.contains(v)) fail(node, path, "must be " + range.describe() + ", got " + format_number(v));
  return v;
}

long long Reader::integer(const YAML::Node& node, std::string_view path, long long lo, long long hi) const {
  if (!node.IsScalar()) fail(node, path, "expected a whole number");
  long long v = 0;
  bool whole = false;
  try {
    v = node.as<long long>();
    whole = true;
  } catch (const YAML::Exception&) {
  }
  if (!whole) {
    double d = 0;
    try {
      d = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, path, "expected a whole number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9.0e15)
      fail(node, path, "expected a whole number, got '" + node.Scalar() + "'");
    v = static_cast<long long>(d);
  }
  if (v < lo || v > hi) {
    const bool min = lo == std::numeric_limits<long long>::min(), max = hi == std::numeric_limits<long long>::max();
    const std::string range = min   ? "<= " + std::to_string(hi)
                              : max ? ">= " + std::to_string(lo)
                                    : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    fail(node, path, "must be " + range + ", got " + std::to_string(v));
  }
  return v;
}

std::uint64_t Reader::unsigned_integer(const YAML::Node& node, std::string_view path) const {
  const std::string t = node.IsScalar() ? node.Scalar() : std::string();
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size())
    fail(node, path, node.IsScalar() ? "expected a non-negative whole number, got '" + t + "'" : "expected a non-negative whole number");
  return v;
}

bool Reader::boolean(const YAML::Node& node, std::string_view path) const {
  if (!node.IsScalar()) fail(node, path, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(node, path, "expected true or false, got '" + node.Scalar() + "'");
  }
}

std::string Reader::string(const YAML::Node& node, std::string_view path) const {
  if (!node.IsScalar()) fail(node, path, "expected a string");
  return node.Scalar();
}

std::size_t Reader::choice(const YAML::Node& node, std::string_view path, std::initializer_list<std::string_view> names) const {
  const std::string s = node.IsScalar() ? node.Scalar() : std::string();
  std::size_t i = 0;
  for (const auto n : names) {
    if (node.IsScalar() && s == n) return i;
    ++i;
  }
  fail(node, path, "expected one of " + list(names) + (node.IsScalar() ? ", got '" + s + "'" : std::string()));
}

void Reader::section(const YAML::Node& node, std::string_view path,
                     const std::vector<std::pair<std::string, Handler>>& keys) const {
  if (!node.IsDefined()) return;
  require_map(node, path);
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) fail(kv.first, path, "a key must be a plain name");
    const std::string& key = kv.first.Scalar();
    const std::string full = join(path, key);
    const Handler* handler = nullptr;
    for (const auto& [name, h] : keys)
      if (name == key) handler = &h;
    if (!handler) {
      std::string allowed;
      for (const auto& [name, h] : keys) allowed += (allowed.empty() ? "" : ", ") + name;
      fail(kv.first, full, "unknown key (allowed: " + allowed + ")");
    }
    for (const auto& s : seen)
      if (s == key) fail(kv.first, full, "duplicate key");
    seen.push_back(key);
    (*handler)(kv.second, full);
  }
}

std::string Reader::join(std::string_view path, std::string_view key) {
  if (path.empty()) return std::string(key);
  return std::string(path) + "." + std::string(key);
}

std::string Reader::index(std::string_view path, std::size_t i) { return std::string(path) + "[" + std::to_string(i) + "]"; }

Error Reader::convert(const YAML::Exception& e) const { return Error(position(file_, e.mark) + ": " + printable(e.msg)); }

}  // namespace darwin::hil::yaml
