#include "darwin/sim/bus/faults.hpp"

#include <charconv>
#include <cmath>

#include "darwin/hil/yaml_config.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/sim/plant.hpp"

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

// Link faults of `all` or of a `devices` entry: drop, bit_error_rate, delay_ms.
void read_link(const hil::yaml::Reader& r, const YAML::Node& node, const std::string& path, LinkFaults& out) {
  using hil::yaml::Range;
  if (node["drop"]) out.drop = r.number(node["drop"], path + ".drop", Range::closed(0.0, 1.0));
  if (node["bit_error_rate"]) out.bit_error_rate = r.number(node["bit_error_rate"], path + ".bit_error_rate", Range::closed(0.0, 1.0));
  if (node["delay_ms"])
    out.delay = BusTime(static_cast<std::int64_t>(std::llround(r.number(node["delay_ms"], path + ".delay_ms", Range::closed(0.0, 60000.0)) * 1e6)));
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

std::pair<std::uint8_t, double> parse_id_value(std::string_view spec) {
  const auto eq = spec.find('=');
  std::uint8_t id = 0;
  double v = 0;
  if (eq == std::string_view::npos || !to_id(spec.substr(0, eq), id) || !to_double(spec.substr(eq + 1), v))
    throw FaultConfigError("expected ID=VALUE (ID 0..253), got '" + std::string(spec) + "'");
  return {id, v};
}

ServoErrorEvent parse_servo_error(std::string_view spec) {
  const std::string s(spec);
  const auto colon = s.find(':');
  const auto at = s.find('@');
  ServoErrorEvent ev;
  if (colon == std::string::npos || at == std::string::npos || at < colon || !to_id(std::string_view(s).substr(0, colon), ev.id))
    throw FaultConfigError("expected ID:ERRORS@SECONDS[+DURATION] (e.g. 7:overload@2.5), got '" + s + "'");
  if (ev.id < 1 || ev.id > kServoCount) throw FaultConfigError("'" + s + "': servo ID must be 1..20");
  ev.bits = parse_error_bits(std::string_view(s).substr(colon + 1, at - colon - 1));
  std::string_view time = std::string_view(s).substr(at + 1);
  const auto plus = time.find('+');
  double t = 0, d = 0;
  if (!to_double(time.substr(0, plus), t) || t < 0)
    throw FaultConfigError("bad time in '" + s + "' (seconds of simulated time, >= 0)");
  ev.at_s = t;
  if (plus != std::string_view::npos) {
    if (!to_double(time.substr(plus + 1), d) || d <= 0)
      throw FaultConfigError("bad duration in '" + s + "' (seconds, > 0)");
    ev.duration_s = d;
  }
  return ev;
}

FaultPlan parse_fault_yaml(const std::string& text, const std::string& origin) {
  using hil::yaml::Range;
  const hil::yaml::Reader r(origin);
  FaultPlan plan;
  try {
    const YAML::Node root = hil::yaml::parse(text, origin);
    if (root.IsNull()) return plan;  // an empty file: no faults
    r.check_keys(root, "", {"seed", "all", "devices", "events"});
    if (root["seed"]) plan.seed = r.unsigned_integer(root["seed"], "seed");
    if (const YAML::Node all = root["all"]) {
      r.check_keys(all, "all", {"drop", "bit_error_rate", "delay_ms"});
      read_link(r, all, "all", plan.all);
    }
    if (const YAML::Node devs = root["devices"]) {
      r.require_sequence(devs, "devices", "devices {id: N, drop: P, ...}");
      for (std::size_t i = 0; i < devs.size(); ++i) {
        const std::string path = hil::yaml::Reader::index("devices", i);
        const YAML::Node d = devs[i];
        r.check_keys(d, path, {"id", "drop", "bit_error_rate", "delay_ms"});
        const auto id = static_cast<std::uint8_t>(r.integer(r.required(d, path, "id"), path + ".id", 0, p::kMaxDeviceId));
        read_link(r, d, path, plan.device(id));
      }
    }
    if (const YAML::Node evs = root["events"]) {
      r.require_sequence(evs, "events", "events {at: SECONDS, servo: ID, error: ...} or {at: SECONDS, power_cut: true}");
      for (std::size_t i = 0; i < evs.size(); ++i) {
        const std::string path = hil::yaml::Reader::index("events", i);
        const YAML::Node e = evs[i];
        r.require_map(e, path);
        if (e["power_cut"]) {
          r.check_keys(e, path, {"at", "power_cut"});
          const double at = r.number(r.required(e, path, "at"), path + ".at", Range::closed(0.0, 1e9));
          if (!r.boolean(e["power_cut"], path + ".power_cut")) r.fail(e["power_cut"], path + ".power_cut", "must be true (or leave the event out)");
          plan.power_cuts.push_back({at});
          continue;
        }
        r.check_keys(e, path, {"at", "servo", "error", "duration"});
        ServoErrorEvent ev;
        ev.at_s = r.number(r.required(e, path, "at"), path + ".at", Range::closed(0.0, 1e9));
        if (!e["servo"]) r.fail(e, path, "an event needs 'servo: ID' and 'error' (or 'power_cut: true')");
        ev.id = static_cast<std::uint8_t>(r.integer(e["servo"], path + ".servo", 1, kServoCount));
        const YAML::Node err = r.required(e, path, "error");
        std::string names;
        if (err.IsSequence()) {
          for (std::size_t k = 0; k < err.size(); ++k) {
            if (k > 0) names += ',';
            names += r.string(err[k], hil::yaml::Reader::index(path + ".error", k));
          }
        } else {
          names = r.string(err, path + ".error");
        }
        try {
          ev.bits = parse_error_bits(names);
        } catch (const FaultConfigError& bad) {
          r.fail(err, path + ".error", bad.what());
        }
        if (e["duration"]) ev.duration_s = r.number(e["duration"], path + ".duration", Range::above_up_to(0.0, 1e9));
        plan.servo_errors.push_back(ev);
      }
    }
  } catch (const hil::yaml::Error& e) {
    throw FaultConfigError(e.what());
  } catch (const YAML::Exception& e) {
    throw FaultConfigError(r.convert(e).what());
  }
  return plan;
}

FaultPlan load_fault_file(const std::string& path) {
  std::string text;
  try {
    text = hil::yaml::read_file(path);
  } catch (const hil::yaml::Error& e) {
    throw FaultConfigError(e.what());
  }
  return parse_fault_yaml(text, path);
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
