#pragma once
// Fault injection, seeded so a failing run can be replayed exactly (--seed). Link faults act on the
// status packets a device sends (drop, bit errors on the wire, extra delay); timed events act at a given
// SIMULATED time (plant seconds), so they repeat exactly under the lockstep clock.
//
// YAML faults file (every key optional):
//   seed: 42
//   all:                      # every device
//     drop: 0.01              # probability that a status packet is not sent (0..1)
//     bit_error_rate: 1e-5    # probability per bit on the wire (0..1)
//     delay_ms: 0.5           # extra delay before each status packet
//   devices:                  # per device, on top of `all`
//     - {id: 7, drop: 1.0}    # servo 7 stays silent (and so does everyone after it in a BULK_READ)
//     - {id: 200, delay_ms: 2}
//   events:
//     - {at: 2.5, servo: 7, error: overload}                        # until the end of the run
//     - {at: 3.0, servo: 9, error: [overheat, voltage], duration: 1.5}
//     - {at: 5.0, power_cut: true}                                  # DXL power drops (DXL_POWER reads 0)
// Servos are IDs 1..20, devices 0..253. Unknown or repeated keys, values of the wrong type or out of
// range and syntax errors are refused (FaultConfigError).
// Error names: voltage (0x01), overheat (0x04), overload (0x20), or a number (bits of those three).
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "darwin/sim/bus/device.hpp"

namespace darwin::sim {

struct LinkFaults {
  double drop = 0.0;
  double bit_error_rate = 0.0;
  BusTime delay{0};
  bool any() const { return drop > 0 || bit_error_rate > 0 || delay.count() > 0; }
};

struct ServoErrorEvent {
  double at_s = 0.0;
  std::uint8_t id = 0;
  std::uint8_t bits = 0;
  std::optional<double> duration_s;  // nullopt: stays raised
};

struct PowerCutEvent {
  double at_s = 0.0;
};

struct FaultPlan {
  std::uint64_t seed = 1;
  LinkFaults all;
  std::map<std::uint8_t, LinkFaults> devices;
  std::vector<ServoErrorEvent> servo_errors;
  std::vector<PowerCutEvent> power_cuts;
  LinkFaults& device(std::uint8_t id) { return devices[id]; }
};

// Every parse problem: one line a person can act on. From a file: "FILE:LINE:COLUMN: 'key.path': what"
// (hil/yaml_config.hpp), e.g. "faults.yaml:3:3: 'all.dorp': unknown key (allowed: drop, bit_error_rate,
// delay_ms)"; from the command-line parsers below: what is wrong, without the option (the caller names it).
class FaultConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

FaultPlan load_fault_file(const std::string& path);  // throws FaultConfigError
// The same from text (`origin`: the file name the messages use).
FaultPlan parse_fault_yaml(const std::string& text, const std::string& origin = "faults");
// "overload", "overheat,voltage", "0x24" -> bits; throws on unknown names or other bits.
std::uint8_t parse_error_bits(std::string_view text);
// "7=0.5" -> (7, 0.5): ID 0..253, any finite number (the caller checks its range).
std::pair<std::uint8_t, double> parse_id_value(std::string_view spec);
// "7:overload@2.5" or "7:overheat,voltage@3+1.5" (ID:ERRORS@T[+DURATION], seconds of simulated time);
// servo IDs 1..20.
ServoErrorEvent parse_servo_error(std::string_view spec);

class FaultInjector {
 public:
  explicit FaultInjector(FaultPlan plan = {});

  const FaultPlan& plan() const { return plan_; }
  bool active() const { return active_; }
  // Draws whether device `id`'s next status packet is lost.
  bool drop(std::uint8_t id);
  // Flips bits of a status packet on the wire; returns how many.
  std::size_t corrupt(std::uint8_t id, std::span<std::uint8_t> bytes);
  BusTime delay(std::uint8_t id) const;

 private:
  double uniform();
  LinkFaults effective(std::uint8_t id) const;

  FaultPlan plan_;
  bool active_ = false;
  std::mt19937_64 rng_;
};

}  // namespace darwin::sim
