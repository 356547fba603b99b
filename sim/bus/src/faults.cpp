#include "darwin/sim/bus/faults.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "darwin/protocols/packet.hpp"

namespace darwin::sim {

namespace p = darwin::protocols;

namespace {

constexpr std::uint8_t kInjectable = p::error_bit::kInputVoltage | p::error_bit::kOverheating | p::error_bit::kOverload;

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

bool to_double(std::string_view s, double& out) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(out);
}

bool to_id(std::string_view s, std::uint8_t& out) {
  const std::string t = trim(s);
  unsigned v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || ptr != t.data() + t.size() || t.empty() || v > p::kMaxDeviceId) return false;
  out = static_cast<std::uint8_t>(v);
  return true;
}

std::string where(const std::string& origin, const YAML::Node& node) {
  const auto m = node.Mark();
  if (m.line < 0) return origin;
  return origin + ":" + std::to_string(m.line + 1);
}

[[noreturn]] void fail(const std::string& origin, const YAML::Node& node, const std::string& msg) {
  throw FaultConfigError(where(origin, node) + ": " + msg);
}

double number(const std::string& origin, const YAML::Node& node, const std::string& key, double lo, double hi) {
  double v = 0;
  if (!node.IsScalar() || !to_double(node.Scalar(), v))
    fail(origin, node, "'" + key + "' must be a number");
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "'" << key << "' = " << v << " is out of range [" << lo << ", " << hi << "]";
    fail(origin, node, os.str());
  }
  return v;
}

void check_keys(const std::string& origin, const YAML::Node& map, std::initializer_list<const char*> allowed,
                const std::string& context) {
  if (!map.IsMap()) fail(origin, map, context + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(origin, kv.first, "unknown key '" + key + "' in " + context + " (expected " + list + ")");
    }
  }
}

void read_link(const std::string& origin, const YAML::Node& node, LinkFaults& out, const std::string& context,
               bool with_id) {
  if (with_id)
    check_keys(origin, node, {"id", "drop", "bit_error_rate", "delay_ms"}, context);
  else
    check_keys(origin, node, {"drop", "bit_error_rate", "delay_ms"}, context);
  if (node["drop"]) out.drop = number(origin, node["drop"], "drop", 0.0, 1.0);
  if (node["bit_error_rate"]) out.bit_error_rate = number(origin, node["bit_error_rate"], "bit_error_rate", 0.0, 1.0);
  if (node["delay_ms"])
    out.delay = BusTime(static_cast<std::int64_t>(std::llround(number(origin, node["delay_ms"], "delay_ms", 0.0, 60000.0) * 1e6)));
}

}  // namespace

std::uint8_t parse_error_bits(std::string_view text) {
  std::uint8_t bits = 0;
  std::string s(text);
  std::size_t start = 0;
  if (trim(s).empty()) throw FaultConfigError("empty error list (expected voltage, overheat, overload)");
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::string name = trim(std::string_view(s).substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (name == "voltage" || name == "input-voltage") {
      bits |= p::error_bit::kInputVoltage;
    } else if (name == "overheat" || name == "overheating") {
      bits |= p::error_bit::kOverheating;
    } else if (name == "overload") {
      bits |= p::error_bit::kOverload;
    } else {
      unsigned v = 0;
      int base = 10;
      std::string digits = name;
      if (digits.rfind("0x", 0) == 0 || digits.rfind("0X", 0) == 0) {
        base = 16;
        digits = digits.substr(2);
      }
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v, base);
      if (digits.empty() || ec != std::errc{} || ptr != digits.data() + digits.size())
        throw FaultConfigError("unknown servo error '" + name + "' (expected voltage, overheat, overload or a bit mask)");
      if (v == 0 || (v & ~kInjectable))
        throw FaultConfigError("servo error mask '" + name + "' may only use bits 0x01 (voltage), 0x04 (overheat), 0x20 (overload)");
      bits |= static_cast<std::uint8_t>(v);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return bits;
}

std::pair<std::uint8_t, double> parse_id_value(std::string_view spec, std::string_view what) {
  const auto eq = spec.find('=');
  std::uint8_t id = 0;
  double v = 0;
  if (eq == std::string_view::npos || !to_id(spec.substr(0, eq), id) || !to_double(spec.substr(eq + 1), v))
    throw FaultConfigError(std::string(what) + ": expected ID=VALUE (ID 0..253), got '" + std::string(spec) + "'");
  return {id, v};
}

ServoErrorEvent parse_servo_error(std::string_view spec) {
  const std::string s(spec);
  const auto colon = s.find(':');
  const auto at = s.find('@');
  ServoErrorEvent ev;
  if (colon == std::string::npos || at == std::string::npos || at < colon || !to_id(std::string_view(s).substr(0, colon), ev.id))
    throw FaultConfigError("--servo-error: expected ID:ERRORS@SECONDS[+DURATION] (e.g. 7:overload@2.5), got '" + s + "'");
  try {
    ev.bits = parse_error_bits(std::string_view(s).substr(colon + 1, at - colon - 1));
  } catch (const FaultConfigError& e) {
    throw FaultConfigError(std::string("--servo-error: ") + e.what());
  }
  std::string_view time = std::string_view(s).substr(at + 1);
  const auto plus = time.find('+');
  double t = 0, d = 0;
  if (!to_double(time.substr(0, plus), t) || t < 0)
    throw FaultConfigError("--servo-error: bad time in '" + s + "' (seconds of simulated time, >= 0)");
  ev.at_s = t;
  if (plus != std::string_view::npos) {
    if (!to_double(time.substr(plus + 1), d) || d <= 0)
      throw FaultConfigError("--servo-error: bad duration in '" + s + "' (seconds, > 0)");
    ev.duration_s = d;
  }
  return ev;
}

FaultPlan parse_fault_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FaultConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  FaultPlan plan;
  if (root.IsNull()) return plan;
  try {
    check_keys(origin, root, {"seed", "all", "devices", "events"}, "the faults file");
    if (root["seed"]) {
      const auto& n = root["seed"];
      std::uint64_t seed = 0;
      const std::string t = n.IsScalar() ? n.Scalar() : "";
      const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), seed);
      if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size()) fail(origin, n, "'seed' must be a non-negative integer");
      plan.seed = seed;
    }
    if (root["all"]) read_link(origin, root["all"], plan.all, "'all'", false);
    if (const auto devs = root["devices"]) {
      if (!devs.IsSequence()) fail(origin, devs, "'devices' must be a list of {id: N, ...}");
      for (const auto& d : devs) {
        if (!d.IsMap() || !d["id"]) fail(origin, d, "each entry of 'devices' needs an 'id'");
        std::uint8_t id = 0;
        if (!d["id"].IsScalar() || !to_id(d["id"].Scalar(), id)) fail(origin, d["id"], "'id' must be 0..253");
        read_link(origin, d, plan.device(id), "a 'devices' entry", true);
      }
    }
    if (const auto evs = root["events"]) {
      if (!evs.IsSequence()) fail(origin, evs, "'events' must be a list");
      for (const auto& e : evs) {
        if (!e.IsMap() || !e["at"]) fail(origin, e, "each event needs 'at' (seconds of simulated time)");
        const double at = number(origin, e["at"], "at", 0.0, 1e9);
        if (e["power_cut"]) {
          check_keys(origin, e, {"at", "power_cut"}, "a power_cut event");
          if (!e["power_cut"].IsScalar() || e["power_cut"].Scalar() != "true")
            fail(origin, e["power_cut"], "'power_cut' must be true");
          plan.power_cuts.push_back({at});
          continue;
        }
        check_keys(origin, e, {"at", "servo", "error", "duration"}, "a servo error event");
        ServoErrorEvent ev;
        ev.at_s = at;
        if (!e["servo"] || !e["servo"].IsScalar() || !to_id(e["servo"].Scalar(), ev.id))
          fail(origin, e, "a servo error event needs 'servo: ID' (or 'power_cut: true')");
        if (!e["error"]) fail(origin, e, "a servo error event needs 'error' (voltage, overheat, overload)");
        std::string names;
        if (e["error"].IsSequence()) {
          for (const auto& n : e["error"]) names += (names.empty() ? "" : ",") + n.as<std::string>();
        } else {
          names = e["error"].as<std::string>();
        }
        try {
          ev.bits = parse_error_bits(names);
        } catch (const FaultConfigError& err) {
          fail(origin, e["error"], err.what());
        }
        if (e["duration"]) ev.duration_s = number(origin, e["duration"], "duration", 1e-9, 1e9);
        plan.servo_errors.push_back(ev);
      }
    }
  } catch (const YAML::Exception& e) {
    throw FaultConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return plan;
}

FaultPlan load_fault_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FaultConfigError(path + ": cannot open faults file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_fault_yaml(ss.str(), path);
}

FaultInjector::FaultInjector(FaultPlan plan) : plan_(std::move(plan)), rng_(plan_.seed) {
  active_ = plan_.all.any();
  for (const auto& [id, f] : plan_.devices) active_ = active_ || f.any();
}

double FaultInjector::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

LinkFaults FaultInjector::effective(std::uint8_t id) const {
  LinkFaults f = plan_.all;
  if (const auto it = plan_.devices.find(id); it != plan_.devices.end()) {
    // Independent causes: either drop loses the packet, either bit-error source flips a bit.
    f.drop = 1.0 - (1.0 - f.drop) * (1.0 - it->second.drop);
    f.bit_error_rate = 1.0 - (1.0 - f.bit_error_rate) * (1.0 - it->second.bit_error_rate);
    f.delay += it->second.delay;
  }
  return f;
}

bool FaultInjector::drop(std::uint8_t id) {
  if (!active_) return false;
  const double p = effective(id).drop;
  if (p <= 0) return false;
  if (p >= 1) return true;
  return uniform() < p;
}

std::size_t FaultInjector::corrupt(std::uint8_t id, std::span<std::uint8_t> bytes) {
  if (!active_) return 0;
  const double ber = effective(id).bit_error_rate;
  if (ber <= 0) return 0;
  const std::size_t bits = bytes.size() * 8;
  std::size_t flipped = 0;
  if (ber >= 1) {
    for (auto& b : bytes) b = static_cast<std::uint8_t>(~b);
    return bits;
  }
  // Geometric gaps between errors: one draw per flipped bit, not per bit.
  const double log_q = std::log1p(-ber);
  auto gap = [&]() {
    const double g = std::floor(std::log1p(-uniform()) / log_q);
    return g > 1e12 ? static_cast<std::size_t>(1e12) : static_cast<std::size_t>(g);
  };
  for (std::size_t pos = gap(); pos < bits; pos += 1 + gap()) {
    bytes[pos / 8] = static_cast<std::uint8_t>(bytes[pos / 8] ^ (1u << (pos % 8)));
    ++flipped;
  }
  return flipped;
}

BusTime FaultInjector::delay(std::uint8_t id) const { return active_ ? effective(id).delay : BusTime{0}; }

}  // namespace darwin::sim
