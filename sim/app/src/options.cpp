#include "options.hpp"

#include <CLI/CLI.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <iostream>

#include "darwin/protocols/units.hpp"

namespace darwin::sim::app {

namespace {

double to_number(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw UsageError(option + ": '" + text + "' is not a number");
  return v;
}

double in_range(const std::string& text, const std::string& option, double lo, double hi) {
  const double v = to_number(text, option);
  if (v < lo || v > hi) throw UsageError(option + ": " + text + " is out of range [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
  return v;
}

std::uint8_t device_id(const std::string& text, const std::string& option) {
  unsigned v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || p != text.data() + text.size() || v > protocols::kMaxDeviceId)
    throw UsageError(option + ": '" + text + "' is not a device ID (0..253)");
  return static_cast<std::uint8_t>(v);
}

// "X,Y,Z": three numbers in [lo, hi].
std::array<double, 3> triple(const std::string& text, const std::string& option, double lo, double hi) {
  std::array<double, 3> v{};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = i < 2 ? text.find(',', pos) : std::string::npos;
    if (i < 2 && comma == std::string::npos) throw UsageError(option + ": '" + text + "' is not three numbers X,Y,Z");
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    if (part.find(',') != std::string::npos) throw UsageError(option + ": '" + text + "' is not three numbers X,Y,Z");
    v[i] = in_range(part, option, lo, hi);
    pos = comma + 1;
  }
  return v;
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
  CLI::App app{
      "darwin-sim: a simulated DARwIn-OP (CM730 fw 0x13 + 20 MX-28 fw 0x1E, optional FSR feet) served\n"
      "byte for byte as Dynamixel protocol 1.0 on a pseudo-tty or a serial port.\n"
      "Example: darwin-sim --pty /tmp/darwin --plant ideal --clock lockstep\n"
      "Options marked UNCONFIRMED choose between behaviours the sources disagree on (sim/README.md).",
      "darwin-sim"};
  app.set_help_flag("-h,--help", "Print this help and exit");

  std::string plant = ode_available() ? "ode" : "ideal", clock = "realtime";
  std::string period = "10", step = "1", baud = "1000000", seed, inter_byte = "100";
  std::string gyro_zero, accel_zero;
  std::string gyro = "firmware", accel_z = "+1", adc_noise = "0", checksum = "reply", bping = "silent";
  std::string faults_file, drop, ber, delay;
  std::vector<std::string> drop_id, ber_id, delay_id, silent, servo_error, power_cut;
  bool no_torque_on_goal = false;

  auto* pty = app.add_option("--pty", o.pty_path, "Serve on a new pseudo-tty; PATH becomes a symlink to its slave (an\n"
                                               "existing PATH is replaced only if it is a stale symlink to /dev/pts)")
                  ->type_name("PATH")->group("Transport");
  auto* serial = app.add_option("--serial", o.serial_device, "Serve on a real serial port (set up like hil's SerialLink)")
                     ->type_name("DEVICE")->group("Transport");
  pty->excludes(serial);
  app.add_option("--baud", baud, "Line rate of --serial in bit/s (default 1000000)")->type_name("N")->group("Transport");

  app.add_option("--plant", plant, std::string("Physics behind the bus: ideal (test plant: servos glide to their goal at\n"
                                               "55 rpm, robot upright and still) or ode (rigid-body DARwIn-OP") +
                                       (ode_available() ? "; default)" : "; not built in this binary)"))
      ->type_name("ideal|ode")->group("Simulation");
  app.add_option("--clock", clock, "lockstep: simulated time advances one --period before each BULK_READ is\n"
                                   "answered (exactly repeatable); realtime: time follows the wall clock (default)")
      ->type_name("lockstep|realtime")->group("Simulation");
  app.add_option("--period", period, "Lockstep control period in ms (default 30)")->type_name("MS")->group("Simulation");
  app.add_option("--step", step, "Realtime: plant step in ms (default 1)")->type_name("MS")->group("Simulation");
  app.add_flag("--wire-timing", o.wire_timing, "Delay every reply by its byte time at the CM730 baud (10 bits/byte)\n"
                                              "plus the device's return delay; bulk replies are chained in time")
      ->group("Simulation");
  app.add_flag("--fsr", o.devices.fsr, "Add the FSR foot boards at IDs 111 (right) and 112 (left)")->group("Simulation");
  app.add_option("--seed", seed, "Seed for every random draw (faults, ADC noise, ODE sensor noise); default 1")
      ->type_name("N")->group("Simulation");
  app.add_option("--inter-byte-timeout", inter_byte, "Gap in ms after which a partial packet is abandoned (default 100)")
      ->type_name("MS")->group("Simulation");
  app.add_flag("-v,--verbose", o.verbose, "Print every packet and reply to stderr")->group("Simulation");
  std::string rt_priority = "0";
  app.add_option("--rt-priority", rt_priority, "Run under SCHED_FIFO at this priority (1..99; needs CAP_SYS_NICE or an\n"
                                               "rtprio limit) so a loaded machine does not delay replies; 0 = normal (default)")
      ->type_name("N")->group("Simulation");

  app.add_option("--gyro-scale", gyro, "UNCONFIRMED gyro sensitivity: firmware (0.448 dps/count, default), older\n"
                                       "(0.896), webots (3.125) or a number in dps/count")
      ->type_name("SCALE")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--accel-z-sign", accel_z, "UNCONFIRMED ACCEL_Z sign: +1 (reads ~640 upright, default) or -1 (~384)")
      ->type_name("+1|-1")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--gyro-zero", gyro_zero, "GYRO_X,GYRO_Y,GYRO_Z at rest, in counts (default 512,512,512; fractions\n"
                                           "are a bias below one count): a unit whose zero is off, for dxl imu-calibrate")
      ->type_name("X,Y,Z")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--accel-zero", accel_zero, "ACCEL_X,ACCEL_Y,ACCEL_Z at 0 g, in counts (default 512,512,512)")
      ->type_name("X,Y,Z")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--adc-noise", adc_noise, "CM730 mic/ADC channels: 512 +- this many counts of uniform noise (default 0)")
      ->type_name("COUNTS")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--mx28-checksum", checksum, "UNCONFIRMED MX-28/FSR reply to a bad checksum: reply (0x10, default),\n"
                                              "like-cm730 (corrupt PING silent) or silent")
      ->type_name("POLICY")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_option("--mx28-broadcast-ping", bping, "UNCONFIRMED MX-28/FSR on a broadcast PING: silent (default; 20 replies\n"
                                                 "would collide) or answer (each answers, in ID order)")
      ->type_name("silent|answer")->group("Firmware (UNCONFIRMED behaviours)");
  app.add_flag("--no-torque-on-goal", no_torque_on_goal, "UNCONFIRMED: a GOAL_POSITION write does NOT switch torque on\n"
                                                          "(default: it does, the framework relies on it)")
      ->group("Firmware (UNCONFIRMED behaviours)");
  app.add_flag("--mx28-partial-word-writes", o.devices.mx28.allow_partial_word_writes,
               "UNCONFIRMED: MX-28/FSR accept writes of half a 2-byte item (default: rejected, 0x08)")
      ->group("Firmware (UNCONFIRMED behaviours)");
  app.add_flag("--mx28-reset-keeps-id", o.devices.mx28.reset_keeps_id_and_baud,
               "RESET keeps ID and baud (default: factory ID 1 / 57600 bps, the servo drops off the bus)")
      ->group("Firmware (UNCONFIRMED behaviours)");

  app.add_option("--faults", faults_file, "YAML faults file (format in sim/README.md); flags below add to it")
      ->type_name("FILE")->group("Fault injection");
  app.add_option("--drop", drop, "Every device loses this fraction of its replies (0..1)")->type_name("P")->group("Fault injection");
  app.add_option("--drop-id", drop_id, "Device ID loses this fraction of its replies (repeatable)")->type_name("ID=P")->group("Fault injection");
  app.add_option("--silent", silent, "Device ID never replies (same as --drop-id ID=1; repeatable)")->type_name("ID")->group("Fault injection");
  app.add_option("--ber", ber, "Bit error rate on every reply (0..1)")->type_name("P")->group("Fault injection");
  app.add_option("--ber-id", ber_id, "Bit error rate on device ID's replies (repeatable)")->type_name("ID=P")->group("Fault injection");
  app.add_option("--delay", delay, "Extra delay in ms before every reply")->type_name("MS")->group("Fault injection");
  app.add_option("--delay-id", delay_id, "Extra delay in ms before device ID's replies (repeatable)")->type_name("ID=MS")->group("Fault injection");
  app.add_option("--servo-error", servo_error, "Raise error bits on servo ID at simulated time T s for D s (or for\n"
                                               "good): ERRORS = voltage, overheat, overload (comma-separated). Repeatable")
      ->type_name("ID:ERRORS@T[+D]")->group("Fault injection");
  app.add_option("--power-cut", power_cut, "Cut DXL power at simulated time T s (DXL_POWER reads 0; repeatable)")
      ->type_name("T")->group("Fault injection");

  app.add_option("--scenario", o.scenario, "ODE plant: scenario YAML (start pose, pushes, buttons, ground)")->type_name("FILE")->group("ODE plant");
  app.add_option("--log", o.log, "ODE plant: ground-truth CSV, one row per control period")->type_name("FILE")->group("ODE plant");
  app.add_flag("--stop-on-fall", o.stop_on_fall, "ODE plant: exit with status 3 when the robot falls")->group("ODE plant");
  app.add_option("--ode-iterations", o.ode_iterations, "ODE plant: QuickStep iterations per step; selects --ode-solver quickstep\n"
                                                      "(default 30 there)")
      ->check(CLI::Range(1, 1000))->type_name("N")->group("ODE plant");
  double ode_step_ms = 0;
  app.add_option("--ode-step", ode_step_ms, "ODE plant: physics step in ms (default 1)")
      ->check(CLI::Range(0.1, 10.0))->type_name("MS")->group("ODE plant");
  app.add_option("--ode-sor", o.ode_sor, "ODE plant: QuickStep over-relaxation (default 1.3); selects --ode-solver quickstep")
      ->check(CLI::Range(0.1, 2.0))->type_name("W")->group("ODE plant");
  app.add_option("--ode-contact-cfm", o.ode_contact_cfm, "ODE plant: ground contact softness CFM (default 1e-4)")
      ->check(CLI::Range(1e-9, 1.0))->type_name("CFM")->group("ODE plant");
  app.add_option("--ode-solver", o.ode_solver, "ODE plant: dantzig (default: dWorldStep, ODE's direct solver, exact)\n"
                                                "or quickstep (iterative, --ode-iterations: faster, not converged, sim/README.md)")
      ->check(CLI::IsMember({"quickstep", "dantzig"}))->type_name("SOLVER")->group("ODE plant");
  app.add_option("--ode-threads", o.ode_threads, "ODE plant: QuickStep threads (default 1). More is SLOWER on this robot\n"
                                                  "(one island, thread hand-offs every iteration) and NOT repeatable\n"
                                                  "(row order depends on thread timing): refused with --clock lockstep")
      ->check(CLI::Range(1, 16))->type_name("N")->group("ODE plant");

  try {
    app.parse(argc, argv);
    o.ode_step_s = ode_step_ms / 1000.0;
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    throw UsageError(msg);
  }

  if (o.pty_path.empty() && o.serial_device.empty()) throw UsageError("one of --pty PATH or --serial DEVICE is required");
  if (!o.pty_path.empty() && !o.serial_device.empty()) throw UsageError("--pty and --serial exclude each other");
  {
    const double b = in_range(baud, "--baud", 1, 20'000'000);
    if (b != std::floor(b)) throw UsageError("--baud: '" + baud + "' is not a whole number");
    o.serial_baud = static_cast<std::uint32_t>(b);
  }
  if (plant == "ideal") {
    o.plant = PlantKind::Ideal;
  } else if (plant == "ode") {
    if (!ode_available()) throw UsageError("--plant ode: this darwin-sim was built without the ODE plant (darwin_sim_ode)");
    o.plant = PlantKind::Ode;
  } else {
    throw UsageError("--plant: '" + plant + "' is not one of ideal, ode");
  }
  if (clock == "lockstep")
    o.clock = ClockKind::Lockstep;
  else if (clock == "realtime")
    o.clock = ClockKind::Realtime;
  else
    throw UsageError("--clock: '" + clock + "' is not one of lockstep, realtime");
  const bool quickstep_knob = o.ode_iterations > 0 || o.ode_sor > 0 || o.ode_threads > 1;
  if (o.ode_solver == "dantzig" && quickstep_knob)
    throw UsageError("--ode-iterations, --ode-sor and --ode-threads apply to --ode-solver quickstep, not dantzig");
  if (o.ode_solver.empty() && quickstep_knob) o.ode_solver = "quickstep";
  if (o.clock == ClockKind::Lockstep && o.ode_threads > 1)
    throw UsageError("--ode-threads: more than 1 thread makes a run depend on thread timing; lockstep runs replay exactly");
  o.period_s = in_range(period, "--period", 0.01, 10'000) / 1000.0;
  o.realtime_step_s = in_range(step, "--step", 0.01, 1000) / 1000.0;
  o.bus.inter_byte_timeout = ms(in_range(inter_byte, "--inter-byte-timeout", 0.001, 60'000));
  o.bus.wire_timing = o.wire_timing;
  if (o.clock == ClockKind::Lockstep) o.bus.lockstep_period_s = o.period_s;
  if (!seed.empty()) {
    const auto [p, ec] = std::from_chars(seed.data(), seed.data() + seed.size(), o.seed);
    if (ec != std::errc{} || p != seed.data() + seed.size()) throw UsageError("--seed: '" + seed + "' is not a non-negative integer");
    o.seed_given = true;
  }

  {
    const double prio = in_range(rt_priority, "--rt-priority", 0, 99);
    if (prio != std::floor(prio)) throw UsageError("--rt-priority: '" + rt_priority + "' is not a whole number");
    o.rt_priority = static_cast<int>(prio);
  }
  if (gyro == "firmware")
    o.devices.cm730.imu.gyro.dps_per_count = protocols::GyroScale::kFirmwareL3G4200D250dps;
  else if (gyro == "older")
    o.devices.cm730.imu.gyro.dps_per_count = protocols::GyroScale::kOlderFirmware500dps;
  else if (gyro == "webots")
    o.devices.cm730.imu.gyro.dps_per_count = protocols::GyroScale::kWebotsBold;
  else
    o.devices.cm730.imu.gyro.dps_per_count = in_range(gyro, "--gyro-scale", 0.001, 100);
  if (accel_z == "+1" || accel_z == "1")
    o.devices.cm730.imu.accel_z_sign = +1;
  else if (accel_z == "-1")
    o.devices.cm730.imu.accel_z_sign = -1;
  else
    throw UsageError("--accel-z-sign: '" + accel_z + "' is not +1 or -1");
  if (!gyro_zero.empty()) o.devices.cm730.gyro_zero = triple(gyro_zero, "--gyro-zero", 0, 1023);
  if (!accel_zero.empty()) o.devices.cm730.accel_zero = triple(accel_zero, "--accel-zero", 0, 1023);
  o.devices.cm730.adc_noise = static_cast<std::uint16_t>(in_range(adc_noise, "--adc-noise", 0, 511));
  const auto policy = parse_checksum_policy(checksum);
  if (!policy) throw UsageError("--mx28-checksum: '" + checksum + "' is not one of reply, like-cm730, silent");
  o.devices.mx28.checksum = *policy;
  if (bping != "silent" && bping != "answer")
    throw UsageError("--mx28-broadcast-ping: '" + bping + "' is not one of silent, answer");
  o.devices.mx28.answer_broadcast_ping = bping == "answer";
  o.devices.mx28.torque_on_goal_write = !no_torque_on_goal;
  // The FSR boards run the same servo-family firmware.
  o.devices.fsr_firmware = static_cast<const DxlOptions&>(o.devices.mx28);

  try {
    if (!faults_file.empty()) o.faults = load_fault_file(faults_file);
    if (!drop.empty()) o.faults.all.drop = in_range(drop, "--drop", 0, 1);
    if (!ber.empty()) o.faults.all.bit_error_rate = in_range(ber, "--ber", 0, 1);
    if (!delay.empty()) o.faults.all.delay = ms(in_range(delay, "--delay", 0, 60'000));
    for (const auto& s : drop_id) {
      const auto [id, v] = parse_id_value(s, "--drop-id");
      if (v < 0 || v > 1) throw UsageError("--drop-id: " + s + ": fraction out of range [0, 1]");
      o.faults.device(id).drop = v;
    }
    for (const auto& s : ber_id) {
      const auto [id, v] = parse_id_value(s, "--ber-id");
      if (v < 0 || v > 1) throw UsageError("--ber-id: " + s + ": rate out of range [0, 1]");
      o.faults.device(id).bit_error_rate = v;
    }
    for (const auto& s : delay_id) {
      const auto [id, v] = parse_id_value(s, "--delay-id");
      if (v < 0 || v > 60'000) throw UsageError("--delay-id: " + s + ": delay out of range [0, 60000] ms");
      o.faults.device(id).delay = ms(v);
    }
    for (const auto& s : silent) o.faults.device(device_id(s, "--silent")).drop = 1.0;
    for (const auto& s : servo_error) {
      const auto ev = parse_servo_error(s);
      if (ev.id < 1 || ev.id > kServoCount) throw UsageError("--servo-error: " + s + ": servo ID must be 1..20");
      o.faults.servo_errors.push_back(ev);
    }
    for (const auto& s : power_cut) o.faults.power_cuts.push_back({in_range(s, "--power-cut", 0, 1e9)});
    for (const auto& ev : o.faults.servo_errors)
      if (ev.id < 1 || ev.id > kServoCount)
        throw UsageError(faults_file + ": servo error event for ID " + std::to_string(ev.id) + ": servo ID must be 1..20");
  } catch (const FaultConfigError& e) {
    throw UsageError(e.what());
  }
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
