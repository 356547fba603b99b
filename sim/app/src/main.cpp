// darwin-sim: the simulated DARwIn-OP bus on a pty or a serial port. See sim/README.md.
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>

#include <utility>  // Boost 1.74 asio/awaitable.hpp needs std::exchange under C++20
#include <boost/asio.hpp>

#include "darwin/hil/pty_offer.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/bus.hpp"
#include "darwin/sim/bus/ideal_plant.hpp"
#include "options.hpp"
#include "server.hpp"

#ifdef DARWIN_SIM_HAVE_ODE
#include "darwin/sim/ode/ground_truth_log.hpp"
#include "darwin/sim/ode/ode_plant.hpp"
#endif

namespace {

using namespace darwin;
using namespace darwin::sim;
using namespace darwin::sim::app;

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitFell = 3;

int run(const SimOptions& opt) {
  std::unique_ptr<Plant> plant;
  DarwinOptions devices = opt.devices;
  std::function<std::optional<int>()> on_step;
#ifdef DARWIN_SIM_HAVE_ODE
  ode::OdePlant* ode_plant = nullptr;
  std::unique_ptr<ode::GroundTruthLog> log;
  double last_log_s = -1e9;
#endif
  if (opt.plant == PlantKind::Ideal) {
    plant = std::make_unique<IdealPlant>();
  } else {
#ifdef DARWIN_SIM_HAVE_ODE
    ode::OdePlantConfig cfg;
    cfg.seed = opt.seed;
    cfg.scenario_path = opt.scenario;
    if (opt.ode_iterations > 0) cfg.quickstep_iterations = opt.ode_iterations;
    if (opt.ode_threads > 0) cfg.threads = opt.ode_threads;
    if (opt.ode_step_s > 0) cfg.step_s = opt.ode_step_s;
    if (opt.ode_sor > 0) cfg.quickstep_sor = opt.ode_sor;
    if (opt.ode_contact_cfm > 0) cfg.contact.soft_cfm = opt.ode_contact_cfm;
    if (opt.ode_solver == "quickstep") cfg.solver = ode::OdeSolver::QuickStep;
    if (opt.ode_solver == "dantzig") cfg.solver = ode::OdeSolver::Dantzig;
    std::string err;
    auto p = ode::make_ode_plant(cfg, &err);
    if (!p) {
      std::cerr << "darwin-sim: error: ODE plant: " << err << "\n";
      return opt.scenario.empty() ? kExitRuntime : kExitUsage;
    }
    ode_plant = p.get();
    // A scenario may start the robot standing: the emulated firmware starts in the matching state.
    const auto& sc = ode_plant->scenario();
    devices.start.dxl_power = sc.servo_power;
    devices.start.torque_on = sc.servo_power && sc.torque_on;
    std::array<std::uint16_t, kServoCount> goal{};
    for (int i = 0; i < kServoCount; ++i) goal[i] = static_cast<std::uint16_t>(sc.start_counts[i]);
    devices.start.goal = goal;
    if (!opt.log.empty()) {
      log = ode::GroundTruthLog::open(opt.log, ode_plant->model(), &err);
      if (!log) {
        std::cerr << "darwin-sim: error: --log " << opt.log << ": " << err << "\n";
        return kExitUsage;
      }
    }
    plant = std::move(p);
#endif
  }

  std::unique_ptr<Bus> bus;
  try {
    bus = std::make_unique<Bus>(*plant, opt.bus, devices, opt.faults);
  } catch (const std::exception& e) {
    std::cerr << "darwin-sim: error: " << e.what() << "\n";
    return kExitUsage;
  }
  if (opt.verbose)
    bus->set_packet_observer([](const InstructionPacket& p) {
      std::cerr << "rx " << protocols::to_hex(p.raw) << "  " << protocols::instruction_name(p.instruction)
                << " id " << int(p.id) << (p.checksum_ok ? "" : " BAD CHECKSUM") << "\n";
    });

#ifdef DARWIN_SIM_HAVE_ODE
  if (ode_plant) {
    on_step = [&, ode_plant]() -> std::optional<int> {
      if (log && ode_plant->time_s() - last_log_s >= opt.period_s - 1e-9) {
        last_log_s = ode_plant->time_s();
        if (!log->write(*ode_plant)) {
          std::cerr << "darwin-sim: error: --log " << opt.log << ": write failed\n";
          return kExitRuntime;
        }
      }
      if (opt.stop_on_fall && ode_plant->fallen()) {
        std::cerr << "darwin-sim: the robot fell at t = " << ode_plant->fall_time_s().value_or(ode_plant->time_s())
                  << " s (--stop-on-fall)\n";
        return kExitFell;
      }
      return std::nullopt;
    };
  }
#endif

  if (opt.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = opt.rt_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::cerr << "darwin-sim: error: --rt-priority " << opt.rt_priority << ": " << std::strerror(errno)
                << " (needs CAP_SYS_NICE or an rtprio limit, see ulimit -r)\n";
      return kExitRuntime;
    }
    ::mlockall(MCL_CURRENT | MCL_FUTURE);  // best effort: no page faults on the reply path
  }

  boost::asio::io_context io;
  std::unique_ptr<hil::PtyOffer> pty;
  int fd = -1;
  if (!opt.pty_path.empty()) {
    auto opened = hil::PtyOffer::open(opt.pty_path);
    if (!opened.offer) {
      std::cerr << "darwin-sim: error: " << opened.status.message << "\n";
      return kExitRuntime;
    }
    pty = std::move(opened.offer);
    fd = pty->master_fd();
    std::cerr << "darwin-sim: serving on " << opt.pty_path << " -> " << pty->slave_path() << "\n";
  } else {
    fd = ::open(opt.serial_device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      std::cerr << "darwin-sim: error: --serial " << opt.serial_device << ": " << std::strerror(errno) << "\n";
      return kExitRuntime;
    }
    hil::SerialOptions so;
    so.baud = opt.serial_baud;
    const auto r = hil::configure_serial_line(fd, opt.serial_baud, so, opt.serial_device);
    if (!r.ok()) {
      std::cerr << "darwin-sim: error: --serial " << opt.serial_device << ": " << r.message << "\n";
      ::close(fd);
      return kExitRuntime;
    }
    std::cerr << "darwin-sim: serving on " << opt.serial_device << " @ " << opt.serial_baud << " bit/s\n";
  }
  int code = 0;
  Server::LockstepSpan span;
  {
    Server server(io, *bus, fd, pty.get(), opt, on_step);
    code = server.run();
    span = server.lockstep_span();
  }
#ifdef DARWIN_SIM_HAVE_ODE
  if (ode_plant && ode_plant->step_count() > 0)
    std::cerr << "darwin-sim: physics: " << ode_plant->step_count() << " steps, "
              << 1e6 * ode_plant->physics_wall_s() / static_cast<double>(ode_plant->step_count()) << " us per step\n";
#endif
  std::uint64_t outside = 0;
  for (int id = 1; id <= 20; ++id) outside += bus->servo(id).goals_outside_limits();
  std::cerr << "darwin-sim: goals outside the servos' CW/CCW limits: " << outside << "\n";
  if (span.periods > 0)
    std::cerr << "darwin-sim: lockstep: " << span.periods << " periods, " << 1e6 * span.wall_s / static_cast<double>(span.periods)
              << " us wall per period (first to last BULK_READ)\n";
  if (pty) pty->remove_link();
  if (opt.pty_path.empty()) ::close(fd);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<SimOptions> opt;
  try {
    opt = parse_options(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "darwin-sim: error: " << e.what() << "\n";
    return kExitUsage;
  }
  if (!opt) return 0;  // --help
  try {
    return run(*opt);
  } catch (const std::exception& e) {
    std::cerr << "darwin-sim: error: " << e.what() << "\n";
    return kExitRuntime;
  }
}
