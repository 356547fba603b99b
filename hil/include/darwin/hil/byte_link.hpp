#pragma once
// ByteLink: the narrow byte pipe a BusMaster (or the simulated bus, serving the other end) talks
// through. Implementations: SerialLink (a real serial port or a pseudo-tty slave, serial_link.hpp);
// tests and the simulator may provide in-memory ones.
//
// Rules for every implementation:
//   * No exceptions on the transaction path. Every call returns a LinkResult; `message` is a line a
//     person can act on ("/dev/ttyUSB0: device vanished (EIO) - was the USB cable unplugged?").
//   * Nothing blocks forever: read_some and write_all take a deadline.
//   * read_some returns Ok with bytes == 0 when the timeout passes without data (a timeout is not a
//     link failure; the caller decides what silence means).
//   * A link whose peer disappeared (USB unplugged, pty master closed) reports Disconnected from then on.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace darwin::hil {

enum class LinkStatus : std::uint8_t {
  Ok,
  NoSuchPort,        // open: ENOENT / ENODEV / ENXIO at open time
  PermissionDenied,  // open: EACCES / EPERM (hint: dialout group)
  NotATty,           // open: the path is not a terminal device
  Busy,              // open: another process holds the port (TIOCEXCL / EBUSY)
  ConfigFailed,      // open: the line could not be set up (e.g. baud rate refused by the driver)
  WriteTimeout,      // write_all: the bytes could not be handed to the driver within the deadline
  Disconnected,      // read/write: the device vanished (EIO, ENXIO, hang-up, EOF)
  IoError,           // any other system error
  Closed,            // the link was closed by its owner
};
const char* to_string(LinkStatus status);

struct LinkResult {
  LinkStatus status = LinkStatus::Ok;
  std::size_t bytes = 0;  // bytes transferred (read_some: 0 on timeout; write_all: bytes written)
  int sys_errno = 0;      // errno behind a failure, 0 otherwise
  std::string message;    // empty on success (no allocation on the good path)

  bool ok() const { return status == LinkStatus::Ok; }
  explicit operator bool() const { return ok(); }

  static LinkResult success(std::size_t n = 0) {
    LinkResult r;
    r.bytes = n;
    return r;
  }
  static LinkResult failure(LinkStatus s, std::string msg, int err = 0) {
    LinkResult r;
    r.status = s;
    r.sys_errno = err;
    r.message = std::move(msg);
    return r;
  }
};

class ByteLink {
 public:
  virtual ~ByteLink() = default;

  // Writes every byte or fails. Gives up with WriteTimeout after `timeout`.
  virtual LinkResult write_all(std::span<const std::uint8_t> bytes, std::chrono::microseconds timeout) = 0;

  // Waits at most `timeout` for input, then reads whatever is available, up to buffer.size() bytes.
  // Ok with bytes == 0 means "nothing arrived in time". A zero timeout polls.
  virtual LinkResult read_some(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) = 0;

  // Throws away everything received so far and not yet read (tcflush(TCIFLUSH) + drain).
  virtual LinkResult discard_input() = 0;

  // Line rate in bits per second used for timing. On a pseudo-tty this is nominal (bytes move as fast
  // as the other process reads them); baud_is_nominal() then returns true.
  virtual std::uint32_t baud() const = 0;
  virtual bool baud_is_nominal() const { return false; }

  // "/dev/ttyUSB0 @ 1000000 baud (FTDI, latency timer 1 ms)", "/dev/pts/5 (pseudo-tty)".
  virtual std::string describe() const = 0;
};

}  // namespace darwin::hil
