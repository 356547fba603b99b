#include "options.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <utility>

#include "darwin/protocols/units.hpp"

#ifdef DARWIN_SIM_HAVE_ODE
#include "darwin/sim/ode/ode_plant.hpp"
#endif

namespace darwin::sim::app {

namespace {

// Every option is read into its type by CLI11; the validators below check the text first, so each bad
// value is one line naming the option: "--drop: 1.5 is out of range [0, 1]".

// A number as the help and the messages print it: "10", "0.001", "1000000".
std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// The whole text is one finite number (strtod: decimal, exponent, hex float).
bool to_number(const std::string& text, double& v) {
  if (text.empty()) return false;
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(v);
}

std::string range_text(double lo, double hi) { return "[" + fmt(lo) + ", " + fmt(hi) + "]"; }

// A number in [lo, hi].
CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        if (!to_number(s, v)) return "'" + s + "' is not a number";
        if (v < lo || v > hi) return s + " is out of range " + range_text(lo, hi);
        return {};
      },
      "", "number_in");
}

// A whole number in [lo, hi] (written as digits, or as a number without a fraction, "1e6"); the text
// is rewritten as plain decimal digits, so CLI11's conversion (base 0) cannot read "010" as octal.
CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        if (!to_number(s, v) || v != std::floor(v)) return "'" + s + "' is not a whole number";
        if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
          return s + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        s = std::to_string(static_cast<long long>(v));
        return {};
      },
      "", "whole_in");
}

// Decimal digits, the whole 64-bit range (seeds); rewritten without leading zeros.
CLI::Validator unsigned_decimal() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::uint64_t v = 0;
        const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc{} || p != s.data() + s.size()) return "'" + s + "' is not a non-negative integer";
        s = std::to_string(v);
        return {};
      },
      "", "unsigned_decimal");
}

// One of the names, mapped to its value (an enum, bool or int), e.g. --plant ideal|ode.
template <class T>
CLI::Validator named(std::vector<std::pair<std::string, T>> names, std::string expected = {}) {
  if (expected.empty())
    for (const auto& [n, v] : names) expected += (expected.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names, expected](std::string& s) -> std::string {
        for (const auto& [n, v] : names)
          if (s == n) {
            s = std::to_string(static_cast<long long>(v));
            return {};
          }
        return "'" + s + "' is not one of " + expected;
      },
      "", "named");
}

CLI::Validator one_of(std::vector<std::string> names) {
  std::string expected;
  for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names, expected](std::string& s) -> std::string {
        for (const auto& n : names)
          if (s == n) return {};
        return "'" + s + "' is not one of " + expected;
      },
      "", "one_of");
}

// The shortest text that reads back as exactly `v` (for the named gyro scales).
std::string exact(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// --gyro-scale firmware|older|webots|NUMBER (dps per count).
CLI::Validator gyro_scale(double lo, double hi) {
  using G = protocols::GyroScale;
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        if (s == "firmware") s = exact(G::kFirmwareL3G4200D250dps);
        else if (s == "older") s = exact(G::kOlderFirmware500dps);
        else if (s == "webots") s = exact(G::kWebotsBold);
        double v = 0;
        if (!to_number(s, v)) return "'" + s + "' is not firmware, older, webots or a number";
        if (v < lo || v > hi) return s + " is out of range " + range_text(lo, hi) + " dps per count";
        return {};
      },
      "", "gyro_scale");
}

// ID=VALUE with ID 0..253 and VALUE in [lo, hi] (--drop-id, --ber-id, --delay-id).
CLI::Validator id_value(double lo, double hi, std::string what) {
  return CLI::Validator(
      [lo, hi, what](std::string& s) -> std::string {
        try {
          const auto [id, v] = parse_id_value(s);
          if (v < lo || v > hi) return s + ": " + what + " out of range " + range_text(lo, hi);
        } catch (const FaultConfigError& e) {
          return e.what();
        }
        return {};
      },
      "", "id_value");
}

// ID:ERRORS@T[+D] (--servo-error).
CLI::Validator servo_error_spec() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        try {
          parse_servo_error(s);
        } catch (const FaultConfigError& e) {
          return e.what();
        }
        return {};
      },
      "", "servo_error");
}

BusTime ms(double v) { return BusTime(static_cast<std::int64_t>(std::llround(v * 1e6))); }

}  // namespace

bool ode_available() {
#ifdef DARWIN_SIM_HAVE_ODE
  return true;
#else
  return false;
#endif
}

std::optional<SimOptions> parse_options(int argc, char** argv) {
  SimOptions o;
  const SimOptions d;  // the defaults, for the help texts
  const auto& cm = d.devices.cm730;
#ifdef DARWIN_SIM_HAVE_ODE
  const ode::OdePlantConfig ode_defaults;
  const std::string ode_iterations = std::to_string(ode_defaults.quickstep_iterations), ode_step = fmt(ode_defaults.step_s * 1e3),
                    ode_sor = fmt(ode_defaults.quickstep_sor), ode_cfm = fmt(ode_defaults.contact.soft_cfm),
                    ode_threads = std::to_string(ode_defaults.threads);
#else
  const std::string ode_iterations = "30", ode_step = "1", ode_sor = "1.3", ode_cfm = "1e-4", ode_threads = "1";
#endif
  CLI::App app{
      "darwin-sim: a simulated DARwIn-OP (CM730 fw 0x13 + 20 MX-28 fw 0x1E, optional FSR feet) served\n"
      "byte for byte as Dynamixel protocol 1.0 on a pseudo-tty or a serial port.\n"
      "Example: darwin-sim --pty /tmp/darwin --plant ideal --clock lockstep\n"
      "Options marked UNCONFIRMED choose between behaviours the sources disagree on (sim/README.md).",
      "darwin-sim"};
  app.set_help_flag("-h,--help", "Print this help and exit");

  o.plant = ode_available() ? PlantKind::Ode : PlantKind::Ideal;
  double period_ms = d.period_s * 1e3, step_ms = d.realtime_step_s * 1e3;
  double inter_byte_ms = std::chrono::duration<double, std::milli>(d.bus.inter_byte_timeout).count();
  std::string faults_file;
  double drop = 0, ber = 0, delay_ms = 0;
  std::vector<std::string> drop_id, ber_id, delay_id, servo_error;
  std::vector<int> silent;
  std::vector<double> power_cut;
  bool no_torque_on_goal = false;
  double ode_step_ms = 0;
  const char* const kTransport = "Transport";
  const char* const kSimulation = "Simulation";
  const char* const kFirmware = "Firmware (UNCONFIRMED behaviours)";
  const char* const kFaults = "Fault injection";
  const char* const kOde = "ODE plant";

  auto* pty = app.add_option("--pty", o.pty_path, "Serve on a new pseudo-tty; PATH becomes a symlink to its slave (an\n"
                                               "existing PATH is replaced only if it is a stale symlink to /dev/pts)")
                  ->type_name("PATH")->group(kTransport);
  auto* serial = app.add_option("--serial", o.serial_device, "Serve on a real serial port (set up like hil's SerialLink)")
                     ->type_name("DEVICE")->group(kTransport);
  pty->excludes(serial);
  app.add_option("--baud", o.serial_baud, "Line rate of --serial in bit/s (default " + std::to_string(d.serial_baud) + ")")
      ->transform(whole_in(1, 20'000'000))->type_name("N")->group(kTransport);

  app.add_option("--plant", o.plant, std::string("Physics behind the bus: ideal (test plant: servos glide to their goal at\n"
                                                 "55 rpm, robot upright and still) or ode (rigid-body DARwIn-OP") +
                                         (ode_available() ? "; default)" : "; not built in this binary)"))
      ->transform(named<PlantKind>({{"ideal", PlantKind::Ideal}, {"ode", PlantKind::Ode}}))
      ->type_name("ideal|ode")->group(kSimulation);
  app.add_option("--clock", o.clock, "lockstep: simulated time advances one --period before each BULK_READ is\n"
                                     "answered (exactly repeatable); realtime: time follows the wall clock (default)")
      ->transform(named<ClockKind>({{"lockstep", ClockKind::Lockstep}, {"realtime", ClockKind::Realtime}}))
      ->type_name("lockstep|realtime")->group(kSimulation);
  app.add_option("--period", period_ms, "Lockstep control period in ms (default " + fmt(period_ms) +
                                            "); also the ODE --log row interval")
      ->check(number_in(0.01, 10'000))->type_name("MS")->group(kSimulation);
  app.add_option("--step", step_ms, "Realtime: plant step in ms (default " + fmt(step_ms) + ")")
      ->check(number_in(0.01, 1000))->type_name("MS")->group(kSimulation);
  app.add_flag("--wire-timing", o.wire_timing, "Delay every reply by its byte time at the CM730 baud (10 bits/byte)\n"
                                              "plus the device's return delay; bulk replies are chained in time")
      ->group(kSimulation);
  app.add_flag("--fsr", o.devices.fsr, "Add the FSR foot boards at IDs 111 (right) and 112 (left)")->group(kSimulation);
  auto* seed = app.add_option("--seed", o.seed, "Seed for every random draw (faults, ADC noise, ODE sensor noise); default " +
                                                    std::to_string(d.seed) + ",\nor the faults file's seed")
                   ->transform(unsigned_decimal())->type_name("N")->group(kSimulation);
  app.add_option("--inter-byte-timeout", inter_byte_ms, "Gap in ms after which a partial packet is abandoned (default " +
                                                            fmt(inter_byte_ms) + ")")
      ->check(number_in(0.001, 60'000))->type_name("MS")->group(kSimulation);
  app.add_flag("-v,--verbose", o.verbose, "Print every packet and reply to stderr")->group(kSimulation);
  app.add_option("--rt-priority", o.rt_priority, "Run under SCHED_FIFO at this priority (1..99; needs CAP_SYS_NICE or an\n"
                                                 "rtprio limit) so a loaded machine does not delay replies; 0 = normal (default)")
      ->transform(whole_in(0, 99))->type_name("N")->group(kSimulation);

  app.add_option("--gyro-scale", o.devices.cm730.imu.gyro.dps_per_count,
                 "UNCONFIRMED gyro sensitivity: firmware (" + fmt(protocols::GyroScale::kFirmwareL3G4200D250dps) +
                     " dps/count, default), older\n(" + fmt(protocols::GyroScale::kOlderFirmware500dps) + "), webots (" +
                     fmt(protocols::GyroScale::kWebotsBold) + ") or a number in dps/count (0.001..100)")
      ->transform(gyro_scale(0.001, 100))->type_name("SCALE")->group(kFirmware);
  app.add_option("--accel-z-sign", o.devices.cm730.imu.accel_z_sign,
                 "UNCONFIRMED ACCEL_Z sign: +1 (reads ~640 upright, default) or -1 (~384)")
      ->transform(named<int>({{"+1", 1}, {"1", 1}, {"-1", -1}}, "+1, -1"))->type_name("+1|-1")->group(kFirmware);
  app.add_option("--gyro-zero", o.devices.cm730.gyro_zero, "GYRO_X,GYRO_Y,GYRO_Z at rest, in counts 0..1023 (default " + fmt(cm.gyro_zero[0]) + "," +
                                               fmt(cm.gyro_zero[1]) + "," + fmt(cm.gyro_zero[2]) + "; fractions\n"
                                               "are a bias below one count): a unit whose zero is off, for dxl imu-calibrate")
      ->delimiter(',')->check(number_in(0, 1023))->type_name("X,Y,Z")->group(kFirmware);
  app.add_option("--accel-zero", o.devices.cm730.accel_zero, "ACCEL_X,ACCEL_Y,ACCEL_Z at 0 g, in counts 0..1023 (default " + fmt(cm.accel_zero[0]) +
                                                 "," + fmt(cm.accel_zero[1]) + "," + fmt(cm.accel_zero[2]) + ")")
      ->delimiter(',')->check(number_in(0, 1023))->type_name("X,Y,Z")->group(kFirmware);
  app.add_option("--adc-noise", o.devices.cm730.adc_noise, "CM730 mic/ADC channels: 512 +- this many counts of uniform noise, 0..511 (default " +
                                                               std::to_string(cm.adc_noise) + ")")
      ->transform(whole_in(0, 511))->type_name("COUNTS")->group(kFirmware);
  app.add_option("--mx28-checksum", o.devices.mx28.checksum, "UNCONFIRMED MX-28/FSR reply to a bad checksum: reply (0x10, default),\n"
                                                             "like-cm730 (corrupt PING silent) or silent")
      ->transform(named<ChecksumPolicy>(
          {{"reply", ChecksumPolicy::Reply}, {"like-cm730", ChecksumPolicy::LikeCm730}, {"silent", ChecksumPolicy::Silent}}))
      ->type_name("POLICY")->group(kFirmware);
  app.add_option("--mx28-broadcast-ping", o.devices.mx28.answer_broadcast_ping,
                 "UNCONFIRMED MX-28/FSR on a broadcast PING: silent (default; 20 replies\n"
                 "would collide) or answer (each answers, in ID order)")
      ->transform(named<bool>({{"silent", false}, {"answer", true}}))->type_name("silent|answer")->group(kFirmware);
  app.add_flag("--no-torque-on-goal", no_torque_on_goal, "UNCONFIRMED: a GOAL_POSITION write does NOT switch torque on\n"
                                                          "(default: it does, the framework relies on it)")
      ->group(kFirmware);
  app.add_flag("--mx28-partial-word-writes", o.devices.mx28.allow_partial_word_writes,
               "UNCONFIRMED: MX-28/FSR accept writes of half a 2-byte item (default: rejected, 0x08)")
      ->group(kFirmware);
  app.add_flag("--mx28-reset-keeps-id", o.devices.mx28.reset_keeps_id_and_baud,
               "RESET keeps ID and baud (default: factory ID 1 / 57600 bps, the servo drops off the bus)")
      ->group(kFirmware);

  app.add_option("--faults", faults_file, "YAML faults file (format in sim/README.md); flags below add to it")
      ->type_name("FILE")->group(kFaults);
  auto* drop_opt = app.add_option("--drop", drop, "Every device loses this fraction of its replies (0..1)")
                       ->check(number_in(0, 1))->type_name("P")->group(kFaults);
  app.add_option("--drop-id", drop_id, "Device ID loses this fraction of its replies (0..1; repeatable)")
      ->check(id_value(0, 1, "fraction"))->type_name("ID=P")->group(kFaults);
  app.add_option("--silent", silent, "Device ID never replies (same as --drop-id ID=1; repeatable)")
      ->transform(whole_in(0, protocols::kMaxDeviceId))->type_name("ID")->group(kFaults);
  auto* ber_opt = app.add_option("--ber", ber, "Bit error rate on every reply (0..1)")
                      ->check(number_in(0, 1))->type_name("P")->group(kFaults);
  app.add_option("--ber-id", ber_id, "Bit error rate on device ID's replies (0..1; repeatable)")
      ->check(id_value(0, 1, "rate"))->type_name("ID=P")->group(kFaults);
  auto* delay_opt = app.add_option("--delay", delay_ms, "Extra delay in ms before every reply (0..60000)")
                        ->check(number_in(0, 60'000))->type_name("MS")->group(kFaults);
  app.add_option("--delay-id", delay_id, "Extra delay in ms before device ID's replies (0..60000; repeatable)")
      ->check(id_value(0, 60'000, "delay in ms"))->type_name("ID=MS")->group(kFaults);
  app.add_option("--servo-error", servo_error, "Raise error bits on servo ID (1..20) at simulated time T s for D s (or for\n"
                                               "good): ERRORS = voltage, overheat, overload (comma-separated). Repeatable")
      ->check(servo_error_spec())->type_name("ID:ERRORS@T[+D]")->group(kFaults);
  app.add_option("--power-cut", power_cut, "Cut DXL power at simulated time T s (DXL_POWER reads 0; repeatable)")
      ->check(number_in(0, 1e9))->type_name("T")->group(kFaults);

  app.add_option("--scenario", o.scenario, "ODE plant: scenario YAML (start pose, pushes, buttons, ground, held)")
      ->type_name("FILE")->group(kOde);
  app.add_option("--log", o.log, "ODE plant: ground-truth CSV, one row per --period of simulated time")->type_name("FILE")->group(kOde);
  app.add_flag("--stop-on-fall", o.stop_on_fall, "ODE plant: exit with status 3 when the robot falls")->group(kOde);
  app.add_option("--ode-iterations", o.ode_iterations, "ODE plant: QuickStep iterations per step, 1..1000; selects --ode-solver\n"
                                                      "quickstep (default " + ode_iterations + " there)")
      ->transform(whole_in(1, 1000))->type_name("N")->group(kOde);
  app.add_option("--ode-step", ode_step_ms, "ODE plant: physics step in ms, 0.1..10 (default " + ode_step + ")")
      ->check(number_in(0.1, 10.0))->type_name("MS")->group(kOde);
  app.add_option("--ode-sor", o.ode_sor, "ODE plant: QuickStep over-relaxation, 0.1..2 (default " + ode_sor +
                                             "); selects --ode-solver quickstep")
      ->check(number_in(0.1, 2.0))->type_name("W")->group(kOde);
  app.add_option("--ode-contact-cfm", o.ode_contact_cfm, "ODE plant: ground contact softness CFM, 1e-9..1 (default " + ode_cfm + ")")
      ->check(number_in(1e-9, 1.0))->type_name("CFM")->group(kOde);
  app.add_option("--ode-solver", o.ode_solver, "ODE plant: dantzig (default: dWorldStep, ODE's direct solver, exact)\n"
                                                "or quickstep (iterative, --ode-iterations: faster, not converged, sim/README.md)")
      ->check(one_of({"quickstep", "dantzig"}))->type_name("SOLVER")->group(kOde);
  app.add_option("--ode-threads", o.ode_threads, "ODE plant: QuickStep threads, 1..16 (default " + ode_threads + "). More is SLOWER on this robot\n"
                                                  "(one island, thread hand-offs every iteration) and NOT repeatable\n"
                                                  "(row order depends on thread timing): refused with --clock lockstep")
      ->transform(whole_in(1, 16))->type_name("N")->group(kOde);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }

  if (o.pty_path.empty() && o.serial_device.empty()) throw UsageError("one of --pty PATH or --serial DEVICE is required");
  if (!o.pty_path.empty() && !o.serial_device.empty()) throw UsageError("--pty and --serial exclude each other");
  if (o.plant == PlantKind::Ode && !ode_available())
    throw UsageError("--plant ode: this darwin-sim was built without the ODE plant (darwin_sim_ode)");
  const bool quickstep_knob = o.ode_iterations > 0 || o.ode_sor > 0 || o.ode_threads > 1;
  if (o.ode_solver == "dantzig" && quickstep_knob)
    throw UsageError("--ode-iterations, --ode-sor and --ode-threads apply to --ode-solver quickstep, not dantzig");
  if (o.ode_solver.empty() && quickstep_knob) o.ode_solver = "quickstep";
  if (o.clock == ClockKind::Lockstep && o.ode_threads > 1)
    throw UsageError("--ode-threads: more than 1 thread makes a run depend on thread timing; lockstep runs replay exactly");
  o.ode_step_s = ode_step_ms / 1000.0;
  o.period_s = period_ms / 1000.0;
  o.realtime_step_s = step_ms / 1000.0;
  o.bus.inter_byte_timeout = ms(inter_byte_ms);
  o.bus.wire_timing = o.wire_timing;
  if (o.clock == ClockKind::Lockstep) o.bus.lockstep_period_s = o.period_s;
  o.seed_given = seed->count() > 0;

  o.devices.mx28.torque_on_goal_write = !no_torque_on_goal;
  // The FSR boards run the same servo-family firmware.
  o.devices.fsr_firmware = static_cast<const DxlOptions&>(o.devices.mx28);

  try {
    if (!faults_file.empty()) o.faults = load_fault_file(faults_file);
  } catch (const FaultConfigError& e) {
    throw UsageError(e.what());
  }
  // The validators have checked every value: these conversions cannot fail.
  if (drop_opt->count()) o.faults.all.drop = drop;
  if (ber_opt->count()) o.faults.all.bit_error_rate = ber;
  if (delay_opt->count()) o.faults.all.delay = ms(delay_ms);
  for (const auto& s : drop_id) {
    const auto [id, v] = parse_id_value(s);
    o.faults.device(id).drop = v;
  }
  for (const auto& s : ber_id) {
    const auto [id, v] = parse_id_value(s);
    o.faults.device(id).bit_error_rate = v;
  }
  for (const auto& s : delay_id) {
    const auto [id, v] = parse_id_value(s);
    o.faults.device(id).delay = ms(v);
  }
  for (const int id : silent) o.faults.device(static_cast<std::uint8_t>(id)).drop = 1.0;
  for (const auto& s : servo_error) o.faults.servo_errors.push_back(parse_servo_error(s));
  for (const double t : power_cut) o.faults.power_cuts.push_back({t});
  if (o.seed_given) o.faults.seed = o.seed;
  else o.seed = o.faults.seed;
  o.devices.cm730.noise_seed = o.seed ^ 0x9E3779B97F4A7C15ull;

  if (o.plant != PlantKind::Ode) {
    if (!o.scenario.empty()) throw UsageError("--scenario needs --plant ode");
    if (!o.log.empty()) throw UsageError("--log needs --plant ode");
    if (o.stop_on_fall) throw UsageError("--stop-on-fall needs --plant ode");
  }
  return o;
}

}  // namespace darwin::sim::app
