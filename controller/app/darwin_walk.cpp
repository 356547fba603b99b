// darwin-walk: the paper's walking controller, driving a DARwIn-OP over a Dynamixel 1.0 bus (the real
// CM730 or darwin-sim; the same code for both). See controller/app/README.md for the options. This file
// is the command line, the port and the printing; the walk itself is WalkLoop (walk_loop.hpp).
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "darwin/controller/io/dxl_robot.hpp"
#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "walk_config.hpp"
#include "walk_loop.hpp"
#include "walk_schedule.hpp"

namespace {

using namespace darwin;
using namespace darwin::controller;
using namespace darwin::controller::app;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "darwin-walk: %s\n", message.c_str());
  return code;
}

void print_startup(const io::StartupReport& r, bool checked) {
  if (!checked) {
    std::printf("darwin-walk: %d servos answer; start-up checks disabled (startup.checks)\n", r.servos);
  } else {
    std::printf("darwin-walk: start-up checks passed: CM730 model 0x%04X firmware 0x%02X, %d servos (firmware 0x%02X..0x%02X), "
                "%.1f V, no alarms%s\n",
                r.cm730_model, r.cm730_firmware, r.servos, r.min_servo_firmware, r.max_servo_firmware, r.voltage_v,
                r.fsr_left || r.fsr_right ? ", FSR feet" : "");
  }
  std::fflush(stdout);
}

void print_summary(const WalkResult& r) {
  const WalkStats& s = r.stats;
  std::printf("darwin-walk: %s after %.2f s; %ld steps; ZMP tracking RMS (%s estimate vs reference) %.1f mm; "
              "bus: %llu transactions, %llu retries, %ld periods with a device missing; %d realtime overruns; "
              "%d goals clamped to servo limits, %d rate-limited; "
              "balance %s, u_s RMS %.3f m/s^3, %d steps adjusted, %d steps out of standing\n",
              r.reason.c_str(), s.walked_s, s.steps, s.zmp_from_fsr ? "FSR" : "IMU", 1000.0 * s.zmp_rms_m,
              static_cast<unsigned long long>(s.bus.transactions), static_cast<unsigned long long>(s.bus.retries),
              s.faults.stale_periods, s.overruns, s.clamped_goals, s.rate_limited_goals, to_string(r.balance_mode), s.u_s_rms,
              s.adjusted_steps, s.step_outs);
}

// The paper's Fig. 5 data: F (integral gain Gi), G (state gain Gx), the parameters, then Gp(l).
void print_preview_gains_csv(const PreviewGains& g) {
  const auto& m = g.params.model;
  std::printf("# F = Gi = %.9g; G = Gx = [%.9g, %.9g, %.9g]; z_c = %.9g m, T = %.9g s, g = %.9g m/s^2, Q = %.9g, R = %.9g, N = %d\n",
              g.gi, g.gx(0), g.gx(1), g.gx(2), m.com_height, m.period, m.gravity, g.params.q_error, g.params.r_input,
              g.horizon_steps);
  std::printf("l,t_s,gp\n");
  for (std::size_t l = 1; l <= g.gp.size(); ++l)
    std::printf("%zu,%.9g,%.9g\n", l, static_cast<double>(l) * m.period, g.gp[l - 1]);
}

// The paper's Fig. 8 data: u_s per axis over the trunk acceleration plane, for X = [1 cm, 0, 0].
void print_fuzzy_surface_csv(const FuzzySupervisor& s) {
  const Eigen::Vector3d error(0.01, 0.0, 0.0);
  std::printf("# u_s (m/s^3) of the shipped rule base for a COM error X = [0.01 m, 0, 0] on each axis; crisp K X = %.9g\n",
              s.crisp(error, error).x());
  std::printf("a_x,a_y,u_s_x,u_s_y\n");
  for (int i = -24; i <= 24; ++i)
    for (int j = -24; j <= 24; ++j) {
      const double ax = 0.25 * i, ay = 0.25 * j;
      std::printf("%.4g,%.4g,%.9g,%.9g\n", ax, ay, s.surface(0, ax, ay, error), s.surface(1, ax, ay, error));
    }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"darwin-walk: ZMP preview-control walking for the DARwIn-OP over a Dynamixel 1.0 bus"};
  std::string port, config_path, log_path, clock_name = "realtime";
  std::vector<std::string> walk_args;
  double duration = 10.0;
  std::uint32_t baud = 1'000'000;
  bool print_gains = false, buttons = false;
  std::string print_csv;
  std::string balance_arg;
  double timeout_margin_ms = 5.0, chain_gap_ms = 3.0;
  cli.add_option("--port", port, "serial port or pseudo-tty of the CM730 (or darwin-sim)");
  cli.add_option("--baud", baud, "line rate in bit/s")->check(CLI::Range(9600u, 4'500'000u));
  cli.add_option("--config", config_path, "YAML configuration (see assets/controller/default.yaml)")->check(CLI::ExistingFile);
  cli.add_option("--walk", walk_args, "walk command VX,VY,WZ[@SECONDS] (m/s, m/s, rad/s); repeat for a sequence");
  cli.add_option("--duration", duration, "seconds for a --walk without @SECONDS (default 10)")->check(CLI::PositiveNumber);
  cli.add_option("--log", log_path, "controller CSV log, one row per tick, flushed as it goes");
  cli.add_option("--clock", clock_name, "realtime (default; absolute-time sleeps) or lockstep (free-running, for darwin-sim --clock lockstep)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  cli.add_option("--timeout-margin-ms", timeout_margin_ms,
                 "fixed part of every reply deadline (default 5 ms: USB round trip with a 1 ms FTDI latency timer; "
                 "see hil/README.md). Raise it for a 16 ms latency timer or a loaded machine")
      ->check(CLI::Range(0.1, 1000.0));
  cli.add_option("--chain-gap-ms", chain_gap_ms,
                 "a BULK_READ gives up on the remaining replies after this long without a byte (default 3 ms; "
                 "on the CM730 one silent device silences the rest). Raise it with a 16 ms FTDI latency timer; 0 = off")
      ->check(CLI::Range(0.0, 1000.0));
  cli.add_option("--balance", balance_arg,
                 "balance loop: preview (preview control alone), gyro (plus IMU joint feedback; default), "
                 "fuzzy (supervisory fuzzy u_s on the state estimate), lqr (its crisp LQR gain), gyro+step and "
                 "fuzzy+step (plus recovery steps: the next landing follows the capture point); overrides balance.mode")
      ->check(CLI::IsMember({"preview", "gyro", "fuzzy", "lqr", "gyro+step", "fuzzy+step"}));
  cli.add_flag("--buttons", buttons,
               "the CM730's buttons run the walk: stand until START, walk the --walk schedule, START again to "
               "finish the step and stand, MODE (standing) for the next balance mode (buttons.modes); "
               "runs until SIGTERM/SIGINT");
  cli.add_flag("--print-gains", print_gains, "print the preview-control gains and the DARE residual, then exit");
  cli.add_option("--print-csv", print_csv,
                 "print, as CSV, preview-gains (Gp(l) against preview time; F = Gi and G = Gx in the header) or "
                 "fuzzy-surface (the supervisor's u_s over a_x, a_y for a 1 cm COM error), then exit")
      ->check(CLI::IsMember({"preview-gains", "fuzzy-surface"}));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(kExitUsage, std::string(e.what()) + " (see --help)");
  }

  WalkConfig cfg;
  if (!config_path.empty())
    if (auto err = load_walk_config(config_path, cfg); !err.empty()) return fail(kExitUsage, err);
  if (!balance_arg.empty()) parse_balance_mode(balance_arg, cfg.balance_mode);  // checked by CLI11
  if (auto err = validate(cfg); !err.empty()) return fail(kExitUsage, "config: " + err);
  std::string error;
  const auto loop = WalkLoop::create(cfg, error);
  if (!loop) return fail(kExitUsage, error);
  if (print_gains) {
    std::printf("%s\n", format_gains(loop->generator().preview().gains(), 16).c_str());
    return kExitOk;
  }
  if (print_csv == "preview-gains") {
    print_preview_gains_csv(loop->generator().preview().gains());
    return kExitOk;
  }
  if (print_csv == "fuzzy-surface") {
    auto supervisor = FuzzySupervisor::create(cfg.fuzzy);
    if (!supervisor) return fail(kExitUsage, "config: fuzzy: " + supervisor.error());
    print_fuzzy_surface_csv(*supervisor);
    return kExitOk;
  }
  if (port.empty()) return fail(kExitUsage, "--port is required (the CM730's serial port or darwin-sim's pty)");

  std::vector<WalkSegment> schedule;
  for (const auto& w : walk_args) {
    auto seg = parse_walk_segment(w, duration, error);
    if (!seg) return fail(kExitUsage, error);
    if (auto reach = check_reachable(seg->command, cfg.generator); !reach.empty()) return fail(kExitUsage, reach);
    schedule.push_back(*seg);
  }
  if (schedule.empty() && buttons)
    return fail(kExitUsage, "--buttons needs --walk: the schedule START walks (e.g. --walk 0.1,0,0@30)");
  if (schedule.empty()) schedule.push_back({WalkCommand{}, duration});  // stand for --duration
  if (!log_path.empty() && !loop->open_log(log_path, error)) return fail(kExitUsage, error);

  hil::SerialOptions link_options;
  link_options.baud = baud;
  auto opened = hil::SerialLink::open(port, link_options);
  if (!opened.link) return fail(kExitPort, opened.status.message);
  hil::BusMasterConfig bus_config;
  bus_config.timing.margin = std::chrono::microseconds(static_cast<std::int64_t>(timeout_margin_ms * 1000));
  bus_config.timing.chain_gap = std::chrono::microseconds(static_cast<std::int64_t>(chain_gap_ms * 1000));
  hil::BusMaster bus(*opened.link, bus_config);
  io::DxlRobotConfig robot_config;
  robot_config.imu = cfg.imu;
  robot_config.checks = cfg.startup_checks;
  io::DxlRobot robot(bus, robot_config);
  if (auto r = robot.connect(); !r.ok()) return fail(kExitRobot, r.message);
  print_startup(robot.startup_report(), cfg.startup_checks.enabled);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  WalkLoopOptions options;
  options.clock = clock_name == "lockstep" ? ClockMode::Lockstep : ClockMode::Realtime;
  options.stop = &g_stop;
  options.buttons = buttons;
  const WalkResult result = loop->run(robot, schedule, options);
  if (!result.log_error.empty()) std::fprintf(stderr, "darwin-walk: %s; stopping the walk\n", result.log_error.c_str());
  if (!result.completed) return fail(result.exit_code, result.reason);
  print_summary(result);
  // A walk that ended standing or released for a fault also says so in one line on stderr.
  if (result.exit_code != kExitOk && result.log_error.empty()) std::fprintf(stderr, "darwin-walk: %s\n", result.reason.c_str());
  return result.exit_code;
}
