#pragma once
// What every dxl command shares: exit codes, the failure that ends a command with one error line, and
// the stop flag set by SIGINT / SIGTERM.
#include <csignal>
#include <cstdint>
#include <string>

namespace dxl_tool {

// kCalibration: imu-calibrate measured something it cannot use (robot not still, turn too small,
// saturated, wrong pose); nothing was written.
enum Exit : int { kOk = 0, kBusFailure = 1, kUsage = 2, kPort = 3, kCalibration = 4, kInterrupted = 130 };

// Thrown up to main, which prints "dxl: error: <message>" and exits with `code`.
struct Failure {
  int code;
  std::string message;
};

// The signal that asked us to stop (SIGINT / SIGTERM), 0 while none did.
inline volatile std::sig_atomic_t g_stop = 0;

struct PortSettings {
  std::string port;  // the robot side (--port)
  std::uint32_t baud = 1'000'000;
  bool fix_latency = false;
};

// dxl tap / decode / replay (recording_commands.cpp).
struct TapArgs {
  std::string pty;   // offer a pty to the host here, or
  std::string host;  // use this serial port for the host
  std::string out;   // the recording
};
int cmd_tap(const PortSettings& port, const TapArgs& args);

int cmd_decode(const std::string& file, bool hex);

struct ReplayArgs {
  std::string file;
  long wait_ms = 200;
  long listen_ms = 20;
  long max_differences = 0;
};
int cmd_replay(const PortSettings& port, const ReplayArgs& args);

// dxl imu-calibrate (imu_calibrate_command.cpp).
struct ImuCalibrateArgs {
  bool scripted = false;
  double angle_deg = 360.0;
  std::string out;            // YAML for darwin-walk --config; empty = print only
  std::string samples;        // every sample as CSV (also after a failure); empty = none
  bool lockstep = false;      // --clock lockstep: sample k is at k * period (darwin-sim --clock lockstep)
  double period_ms = 10.0;
  double still_s = 1.0;
  double timeout_s = 20.0;
};
int cmd_imu_calibrate(const PortSettings& port, const ImuCalibrateArgs& args, bool json, double timeout_margin_ms,
                      int retries);

}  // namespace dxl_tool
