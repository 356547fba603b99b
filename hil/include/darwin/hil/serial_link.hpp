#pragma once
// SerialLink: a ByteLink over a Linux serial port (USB2Dynamixel / CM730 FTDI at /dev/ttyUSB*, on-board
// UARTs) or a pseudo-tty slave (/dev/pts/N, as served by darwin-sim). Built on Boost.Asio's
// posix::stream_descriptor (non-blocking) with poll() deadlines; it never blocks forever.
//
// Line set-up (configure_serial_line, reference dynamixel-cm730-mx28.md §9):
//   * termios raw: cfmakeraw, CS8, no parity, 1 stop bit, CLOCAL | CREAD, no flow control,
//     VMIN = 1 / VTIME = 0 on an O_NONBLOCK fd: an empty queue reads as EAGAIN, a hung-up line as
//     EOF; deadlines come from poll(), never from the tty driver.
//   * Baud: the standard Bxxxx constant when one matches exactly (B1000000 for 1 Mbps), otherwise
//     termios2 / BOTHER (TCSETS2) for non-standard rates such as 2,000,000/(n+1). On a pty the rate
//     is accepted as nominal: ioctls a pty does not implement are tolerated (ENOTTY / EINVAL).
//   * TIOCEXCL (exclusive open; a second opener gets "port busy"), cleared again on close.
//   * ASYNC_LOW_LATENCY via TIOCGSERIAL/TIOCSSERIAL where the driver supports it (skipped on a pty).
//   * FTDI (ttyUSB*): reads /sys/bus/usb-serial/devices/<tty>/latency_timer. If it is above 1 ms a
//     warning with the exact fix is sent to the diagnostics sink; with fix_latency_timer = true the
//     value 1 is written when permitted.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "darwin/hil/byte_link.hpp"

namespace darwin::hil {

// Receives human-readable warnings and notes (one line each, no trailing newline).
using DiagnosticSink = std::function<void(std::string_view line)>;
// Prints "warning: <line>" to stderr.
DiagnosticSink stderr_diagnostics();

struct SerialOptions {
  std::uint32_t baud = 1'000'000;
  bool exclusive = true;           // TIOCEXCL
  bool low_latency = true;         // ASYNC_LOW_LATENCY where supported
  bool fix_latency_timer = false;  // write 1 to the FTDI latency_timer when it is > 1 ms and we may
  bool check_latency_timer = true; // read and warn about the FTDI latency timer
  DiagnosticSink diagnostics;      // empty: stderr_diagnostics()
  // Test hook: where the usb-serial sysfs tree lives (default /sys/bus/usb-serial/devices).
  std::string sysfs_usb_serial_root = "/sys/bus/usb-serial/devices";
};

// What configure_serial_line found and did.
struct LineInfo {
  bool is_pty = false;
  bool baud_applied = false;        // false on a pty that ignored the rate (baud is nominal)
  std::string baud_method;          // "B1000000", "BOTHER", "nominal (pty)"
  bool exclusive = false;           // TIOCEXCL set
  bool low_latency = false;         // ASYNC_LOW_LATENCY set (or already set)
  std::optional<int> latency_timer_ms;  // FTDI only
  bool latency_timer_fixed = false;
  std::vector<std::string> notes;   // what was skipped and why
};

// Sets up an already-open tty fd the way SerialLink does (also used by darwin-sim --serial to serve
// the bus on a real port). `device_path` is only used for the FTDI sysfs lookup and messages; pass
// "" to skip the latency-timer check. Never throws.
LinkResult configure_serial_line(int fd, std::uint32_t baud, const SerialOptions& options,
                                 const std::string& device_path = {}, LineInfo* info = nullptr);

// True when fd is a pseudo-terminal (slave /dev/pts/N or a master).
bool is_pseudo_terminal(int fd);

// "ttyUSB0" for "/dev/ttyUSB0" or a /dev/serial/by-id/... symlink to it; "" if not resolvable.
std::string tty_kernel_name(const std::string& device_path);

// The FTDI latency timer of a usb-serial tty ("ttyUSB0"), or nullopt if there is none.
std::optional<int> read_ftdi_latency_timer(const std::string& tty_name,
                                           const std::string& sysfs_root = "/sys/bus/usb-serial/devices");
// Writes `ms` to the latency timer; returns false with a reason (e.g. permission denied).
bool write_ftdi_latency_timer(const std::string& tty_name, int ms, std::string* error = nullptr,
                              const std::string& sysfs_root = "/sys/bus/usb-serial/devices");
// The warning text with the exact commands to fix a latency timer above 1 ms.
std::string latency_timer_advice(const std::string& tty_name, int current_ms);

class SerialLink final : public ByteLink {
 public:
  struct OpenResult {
    std::unique_ptr<SerialLink> link;  // null on failure
    LinkResult status;                 // why it failed (NoSuchPort, PermissionDenied, NotATty, Busy, ...)
    LineInfo line;
  };
  // Opens `path` with O_RDWR | O_NOCTTY | O_NONBLOCK and configures it. Never throws.
  static OpenResult open(const std::string& path, const SerialOptions& options = {});

  ~SerialLink() override;
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  LinkResult write_all(std::span<const std::uint8_t> bytes, std::chrono::microseconds timeout) override;
  LinkResult read_some(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) override;
  LinkResult discard_input() override;
  std::uint32_t baud() const override { return baud_; }
  bool baud_is_nominal() const override { return line_.is_pty || !line_.baud_applied; }
  std::string describe() const override;

  const std::string& path() const { return path_; }
  const LineInfo& line_info() const { return line_; }
  int native_handle() const;
  bool is_open() const;
  void close();

 private:
  struct Impl;
  SerialLink(std::unique_ptr<Impl> impl, std::string path, std::uint32_t baud, LineInfo line);
  LinkResult fail_io(const char* what, int err);

  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::uint32_t baud_ = 0;
  LineInfo line_;
  LinkStatus sticky_ = LinkStatus::Ok;  // Disconnected / Closed once it happened
};

}  // namespace darwin::hil
