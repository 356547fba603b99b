#pragma once
// darwin-sim command line: every option, parsed and validated into one struct. Bad input yields one
// error line (UsageError) and exit status 2; see sim/README.md for the meaning of every option.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "darwin/sim/bus/bus.hpp"
#include "darwin/sim/bus/faults.hpp"

namespace darwin::sim::app {

enum class PlantKind { Ideal, Ode };
enum class ClockKind { Lockstep, Realtime };

struct SimOptions {
  // transport (exactly one)
  std::string pty_path;
  std::string serial_device;
  std::uint32_t serial_baud = 1'000'000;

  PlantKind plant = PlantKind::Ideal;
  ClockKind clock = ClockKind::Realtime;
  double period_s = 0.010;
  double realtime_step_s = 0.001;
  bool wire_timing = false;
  std::uint64_t seed = 1;
  bool seed_given = false;

  BusConfig bus;
  DarwinOptions devices;
  FaultPlan faults;

  // ODE plant pass-through
  std::string scenario;
  std::string log;
  bool stop_on_fall = false;
  int ode_iterations = 0;          // 0 = the plant's default
  double ode_step_s = 0;           // 0 = the plant's default
  double ode_sor = 0;              // 0 = the plant's default
  double ode_contact_cfm = 0;      // 0 = the plant's default
  std::string ode_solver;          // "" = the plant's default; quickstep | dantzig
  int ode_threads = 0;             // 0 = the plant's default (1); > 1 not with --clock lockstep

  bool verbose = false;
  int rt_priority = 0;  // > 0: run under SCHED_FIFO at this priority
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

bool ode_available();

// Parses argv. Returns nullopt after printing --help (exit 0). Throws UsageError with one line.
std::optional<SimOptions> parse_options(int argc, char** argv);

}  // namespace darwin::sim::app
