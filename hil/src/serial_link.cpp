#include "darwin/hil/serial_link.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/system/error_code.hpp>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>

#include "termios2.hpp"

namespace darwin::hil {

namespace {

using Clock = std::chrono::steady_clock;

std::string errno_name(int err) {
  switch (err) {
    case EIO: return "EIO";
    case ENXIO: return "ENXIO";
    case ENODEV: return "ENODEV";
    case ENOENT: return "ENOENT";
    case EACCES: return "EACCES";
    case EPERM: return "EPERM";
    case EBUSY: return "EBUSY";
    case ENOTTY: return "ENOTTY";
    case EINVAL: return "EINVAL";
    case EAGAIN: return "EAGAIN";
    case EPIPE: return "EPIPE";
    default: return "errno " + std::to_string(err);
  }
}

std::string sys_text(int err) { return std::string(std::strerror(err)) + " (" + errno_name(err) + ")"; }

bool is_vanish_errno(int err) {
  return err == EIO || err == ENXIO || err == ENODEV || err == EPIPE || err == ESHUTDOWN ||
         err == ECONNRESET || err == EBADF;
}

struct BaudConstant {
  std::uint32_t rate;
  speed_t constant;
  const char* name;
};
constexpr BaudConstant kBaudConstants[] = {
    {9600, B9600, "B9600"},         {19200, B19200, "B19200"},       {38400, B38400, "B38400"},
    {57600, B57600, "B57600"},      {115200, B115200, "B115200"},    {230400, B230400, "B230400"},
    {460800, B460800, "B460800"},   {500000, B500000, "B500000"},    {576000, B576000, "B576000"},
    {921600, B921600, "B921600"},   {1000000, B1000000, "B1000000"}, {1152000, B1152000, "B1152000"},
    {1500000, B1500000, "B1500000"}, {2000000, B2000000, "B2000000"}, {2500000, B2500000, "B2500000"},
    {3000000, B3000000, "B3000000"}, {3500000, B3500000, "B3500000"}, {4000000, B4000000, "B4000000"},
};

const BaudConstant* standard_baud(std::uint32_t rate) {
  for (const auto& b : kBaudConstants)
    if (b.rate == rate) return &b;
  return nullptr;
}

// poll() with microsecond resolution; returns poll's result (EINTR is retried by the caller).
int poll_for(int fd, short events, std::chrono::microseconds timeout, short& revents) {
  pollfd p{fd, events, 0};
  if (timeout.count() < 0) timeout = std::chrono::microseconds(0);
  timespec ts{static_cast<time_t>(timeout.count() / 1'000'000),
              static_cast<long>((timeout.count() % 1'000'000) * 1000)};
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  revents = p.revents;
  return r;
}

}  // namespace

DiagnosticSink stderr_diagnostics() {
  return [](std::string_view line) {
    std::cerr << "warning: " << line << '\n';
    std::cerr.flush();
  };
}

bool is_pseudo_terminal(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned maj = major(st.st_rdev);
  const unsigned min = minor(st.st_rdev);
  if (maj >= 136 && maj <= 143) return true;  // UNIX98 pty slaves (/dev/pts/N)
  if (maj >= 128 && maj <= 135) return true;  // UNIX98 pty masters
  if (maj == 5 && min == 2) return true;      // /dev/ptmx
  if (maj == 2 || maj == 3) return true;      // legacy BSD ptys
  return false;
}

std::string tty_kernel_name(const std::string& device_path) {
  if (device_path.empty()) return {};
  char resolved[PATH_MAX];
  std::string path = device_path;
  if (::realpath(device_path.c_str(), resolved)) path = resolved;
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::optional<int> read_ftdi_latency_timer(const std::string& tty_name, const std::string& sysfs_root) {
  if (tty_name.empty()) return std::nullopt;
  std::ifstream in(sysfs_root + "/" + tty_name + "/latency_timer");
  int ms = 0;
  if (!in || !(in >> ms)) return std::nullopt;
  return ms;
}

bool write_ftdi_latency_timer(const std::string& tty_name, int ms, std::string* error,
                              const std::string& sysfs_root) {
  const std::string file = sysfs_root + "/" + tty_name + "/latency_timer";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    if (error) *error = file + ": " + sys_text(errno);
    return false;
  }
  const std::string text = std::to_string(ms) + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int err = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(text.size())) {
    if (error) *error = file + ": " + sys_text(err);
    return false;
  }
  return true;
}

std::string latency_timer_advice(const std::string& tty_name, int current_ms) {
  return "/dev/" + tty_name + ": FTDI latency timer is " + std::to_string(current_ms) +
         " ms, so every reply can arrive up to that late and Dynamixel transactions time out or crawl. "
         "Fix now: echo 1 | sudo tee /sys/bus/usb-serial/devices/" + tty_name +
         "/latency_timer ; permanently: add the udev rule "
         "ACTION==\"add\", SUBSYSTEM==\"usb-serial\", DRIVER==\"ftdi_sio\", ATTR{latency_timer}=\"1\" "
         "to /etc/udev/rules.d/99-ftdi-latency.rules (then: sudo udevadm control --reload; replug)";
}

LinkResult configure_serial_line(int fd, std::uint32_t baud, const SerialOptions& options,
                                 const std::string& device_path, LineInfo* info_out) {
  LineInfo local;
  LineInfo& info = info_out ? *info_out : local;
  info = LineInfo{};
  const DiagnosticSink warn = options.diagnostics ? options.diagnostics : stderr_diagnostics();
  const std::string label = device_path.empty() ? "fd " + std::to_string(fd) : device_path;

  if (!::isatty(fd))
    return LinkResult::failure(LinkStatus::NotATty,
                               label + ": not a tty (a serial port such as /dev/ttyUSB0 or a pty such as /dev/pts/3 is needed)",
                               ENOTTY);
  info.is_pty = is_pseudo_terminal(fd);
  if (baud == 0) return LinkResult::failure(LinkStatus::ConfigFailed, label + ": baud rate 0 is not a rate", EINVAL);

  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int err = errno;
    return LinkResult::failure(is_vanish_errno(err) ? LinkStatus::Disconnected : LinkStatus::ConfigFailed,
                               label + ": tcgetattr failed: " + sys_text(err), err);
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS | HUPCL);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN = 1, VTIME = 0: with O_NONBLOCK an empty queue reads as EAGAIN and only a hung-up line
  // reads as 0 (EOF). (VMIN = 0 would make "no data" and "device gone" both read as 0.) Deadlines
  // come from poll(), never from the tty driver.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const BaudConstant* standard = standard_baud(baud);
  if (standard) {
    ::cfsetispeed(&tio, standard->constant);
    ::cfsetospeed(&tio, standard->constant);
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int err = errno;
    if (!(info.is_pty && (err == EINVAL || err == ENOTTY)))
      return LinkResult::failure(is_vanish_errno(err) ? LinkStatus::Disconnected : LinkStatus::ConfigFailed,
                                 label + ": cannot set raw mode at " + std::to_string(baud) + " baud: " + sys_text(err),
                                 err);
    info.notes.push_back("pty refused tcsetattr (" + errno_name(err) + "), ignored");
  } else if (standard) {
    info.baud_applied = true;
    info.baud_method = standard->name;
  }

  if (!standard) {
    const int err = detail::set_baud_bother(fd, baud);
    if (err == 0) {
      std::uint32_t actual = 0;
      if (detail::get_baud_termios2(fd, actual) == 0 && actual != 0 && !info.is_pty) {
        const double off = std::abs(static_cast<double>(actual) - baud) / baud;
        if (off > 0.02)
          return LinkResult::failure(LinkStatus::ConfigFailed,
                                     label + ": driver set " + std::to_string(actual) + " baud instead of " +
                                         std::to_string(baud) + " (more than 2% off)",
                                     EINVAL);
      }
      info.baud_applied = true;
      info.baud_method = "BOTHER";
    } else if (info.is_pty) {
      info.notes.push_back("pty ignored termios2 rate (" + errno_name(err) + ")");
    } else {
      return LinkResult::failure(LinkStatus::ConfigFailed,
                                 label + ": driver refused " + std::to_string(baud) + " baud (termios2/BOTHER): " +
                                     sys_text(err),
                                 err);
    }
  }
  if (info.is_pty) {
    info.baud_applied = false;  // a pty moves bytes at memory speed; the rate is only nominal
    info.baud_method = "nominal (pty)";
  }

  if (options.exclusive) {
    if (::ioctl(fd, TIOCEXCL) == 0) {
      info.exclusive = true;
    } else {
      info.notes.push_back(std::string("TIOCEXCL not supported (") + errno_name(errno) + ")");
    }
  }

  if (options.low_latency && !info.is_pty) {
    serial_struct ss{};
    if (::ioctl(fd, TIOCGSERIAL, &ss) == 0) {
      if (ss.flags & ASYNC_LOW_LATENCY) {
        info.low_latency = true;
      } else {
        ss.flags |= ASYNC_LOW_LATENCY;
        if (::ioctl(fd, TIOCSSERIAL, &ss) == 0)
          info.low_latency = true;
        else
          info.notes.push_back(std::string("ASYNC_LOW_LATENCY refused (") + errno_name(errno) + ")");
      }
    } else {
      info.notes.push_back(std::string("driver has no TIOCGSERIAL (") + errno_name(errno) + ")");
    }
  } else if (info.is_pty) {
    info.notes.push_back("pty: TIOCSSERIAL / low-latency skipped");
  }

  if (options.check_latency_timer && !info.is_pty && !device_path.empty()) {
    const std::string name = tty_kernel_name(device_path);
    info.latency_timer_ms = read_ftdi_latency_timer(name, options.sysfs_usb_serial_root);
    if (info.latency_timer_ms && *info.latency_timer_ms > 1) {
      std::string why;
      if (options.fix_latency_timer && write_ftdi_latency_timer(name, 1, &why, options.sysfs_usb_serial_root)) {
        info.latency_timer_fixed = true;
        info.latency_timer_ms = read_ftdi_latency_timer(name, options.sysfs_usb_serial_root);
        warn("/dev/" + name + ": FTDI latency timer lowered to 1 ms (was higher)");
      } else {
        std::string text = latency_timer_advice(name, *info.latency_timer_ms);
        if (options.fix_latency_timer) text += " [could not fix it: " + why + "]";
        warn(text);
      }
    }
  }

  ::tcflush(fd, TCIOFLUSH);
  return LinkResult::success();
}

// ---- SerialLink ---------------------------------------------------------------------------------

struct SerialLink::Impl {
  boost::asio::io_context io;
  boost::asio::posix::stream_descriptor sd{io};
  bool exclusive = false;
};

SerialLink::SerialLink(std::unique_ptr<Impl> impl, std::string path, std::uint32_t baud, LineInfo line)
    : impl_(std::move(impl)), path_(std::move(path)), baud_(baud), line_(std::move(line)) {}

SerialLink::~SerialLink() { close(); }

SerialLink::OpenResult SerialLink::open(const std::string& path, const SerialOptions& options) {
  OpenResult out;
  if (path.empty()) {
    out.status = LinkResult::failure(LinkStatus::NoSuchPort, "no port given (use --port /dev/ttyUSB0)", ENOENT);
    return out;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    switch (err) {
      case ENOENT:
        out.status = LinkResult::failure(
            LinkStatus::NoSuchPort,
            path + ": no such port (is the robot connected and powered? see ls /dev/ttyUSB* /dev/serial/by-id/)", err);
        break;
      case ENXIO:
      case ENODEV:
        out.status = LinkResult::failure(LinkStatus::NoSuchPort,
                                         path + ": device not present (" + errno_name(err) + "); replug it", err);
        break;
      case EACCES:
      case EPERM:
        out.status = LinkResult::failure(
            LinkStatus::PermissionDenied,
            path + ": permission denied; add yourself to the dialout group (sudo usermod -aG dialout $USER, then log in again)",
            err);
        break;
      case EBUSY:
        out.status = LinkResult::failure(LinkStatus::Busy,
                                         path + ": port busy, another process holds it open exclusively (see: fuser -v " +
                                             path + ")",
                                         err);
        break;
      case EISDIR:
        out.status = LinkResult::failure(LinkStatus::NotATty, path + ": not a tty (it is a directory)", err);
        break;
      case EIO:
        out.status = LinkResult::failure(LinkStatus::Disconnected,
                                         path + ": device vanished (EIO at open; for a pty: its master was closed)", err);
        break;
      default:
        out.status = LinkResult::failure(LinkStatus::IoError, path + ": cannot open: " + sys_text(err), err);
    }
    return out;
  }
  if (!::isatty(fd)) {
    ::close(fd);
    out.status = LinkResult::failure(LinkStatus::NotATty,
                                     path + ": not a tty (a serial port such as /dev/ttyUSB0 or a pty such as /dev/pts/3 is needed)",
                                     ENOTTY);
    return out;
  }
  if (options.exclusive && ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    out.status = LinkResult::failure(
        LinkStatus::Busy, path + ": port busy, another process is using it (see: fuser -v " + path + ")", err);
    return out;
  }
  auto status = configure_serial_line(fd, options.baud, options, path, &out.line);
  if (!status.ok()) {
    ::close(fd);
    out.status = std::move(status);
    return out;
  }
  auto impl = std::make_unique<Impl>();
  boost::system::error_code ec;
  impl->sd.assign(fd, ec);
  if (!ec) impl->sd.non_blocking(true, ec);
  if (ec) {
    if (out.line.exclusive) ::ioctl(fd, TIOCNXCL);
    impl->sd.release();
    ::close(fd);
    out.status = LinkResult::failure(LinkStatus::IoError, path + ": " + ec.message(), ec.value());
    return out;
  }
  impl->exclusive = out.line.exclusive;
  out.link.reset(new SerialLink(std::move(impl), path, options.baud, out.line));
  out.status = LinkResult::success();
  return out;
}

int SerialLink::native_handle() const { return is_open() ? impl_->sd.native_handle() : -1; }
bool SerialLink::is_open() const { return impl_ && impl_->sd.is_open(); }

void SerialLink::close() {
  if (!is_open()) return;
  const int fd = impl_->sd.native_handle();
  if (impl_->exclusive) ::ioctl(fd, TIOCNXCL);  // the flag outlives us on a tty someone else holds
  boost::system::error_code ec;
  impl_->sd.close(ec);
  sticky_ = LinkStatus::Closed;
}

LinkResult SerialLink::fail_io(const char* what, int err) {
  if (is_vanish_errno(err)) {
    sticky_ = LinkStatus::Disconnected;
    return LinkResult::failure(LinkStatus::Disconnected,
                               path_ + ": device vanished during " + what + " (" + errno_name(err) +
                                   "); USB cable unplugged, robot powered off or simulator exited? Reopen the port.",
                               err);
  }
  return LinkResult::failure(LinkStatus::IoError, path_ + ": " + what + " failed: " + sys_text(err), err);
}

namespace {
LinkResult sticky_failure(LinkStatus s, const std::string& path) {
  if (s == LinkStatus::Closed) return LinkResult::failure(s, path + ": link is closed", EBADF);
  return LinkResult::failure(s, path + ": device vanished earlier; reopen the port", EIO);
}
}  // namespace

LinkResult SerialLink::write_all(std::span<const std::uint8_t> bytes, std::chrono::microseconds timeout) {
  if (sticky_ != LinkStatus::Ok) return sticky_failure(sticky_, path_);
  const auto deadline = Clock::now() + timeout;
  std::size_t done = 0;
  while (done < bytes.size()) {
    boost::system::error_code ec;
    const std::size_t n =
        impl_->sd.write_some(boost::asio::buffer(bytes.data() + done, bytes.size() - done), ec);
    done += n;
    if (!ec) continue;
    if (ec == boost::asio::error::would_block || ec == boost::asio::error::try_again) {
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now());
      if (left.count() <= 0) {
        LinkResult r = LinkResult::failure(
            LinkStatus::WriteTimeout,
            path_ + ": write timed out after " + std::to_string(done) + " of " + std::to_string(bytes.size()) +
                " bytes (output blocked; flow control or a stalled reader?)",
            EAGAIN);
        r.bytes = done;
        return r;
      }
      short rev = 0;
      const int pr = poll_for(impl_->sd.native_handle(), POLLOUT, left, rev);
      if (pr < 0 && errno != EINTR) return fail_io("write", errno);
      if (pr > 0 && (rev & (POLLERR | POLLHUP | POLLNVAL)) && !(rev & POLLOUT)) return fail_io("write", EIO);
      continue;
    }
    if (ec == boost::asio::error::interrupted) continue;
    return fail_io("write", ec.value());
  }
  return LinkResult::success(done);
}

LinkResult SerialLink::read_some(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) {
  if (sticky_ != LinkStatus::Ok) return sticky_failure(sticky_, path_);
  if (buffer.empty()) return LinkResult::success(0);
  const auto deadline = Clock::now() + timeout;
  const int fd = impl_->sd.native_handle();
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now());
    short rev = 0;
    const int pr = poll_for(fd, POLLIN, left.count() > 0 ? left : std::chrono::microseconds(0), rev);
    if (pr < 0) {
      if (errno == EINTR) {
        if (left.count() <= 0) return LinkResult::success(0);
        continue;
      }
      return fail_io("read", errno);
    }
    if (pr == 0) return LinkResult::success(0);
    if ((rev & POLLNVAL)) return fail_io("read", EBADF);
    // POLLIN (possibly with POLLHUP: read what is left first; a hung-up tty then reads 0 = EOF).
    boost::system::error_code ec;
    const std::size_t n = impl_->sd.read_some(boost::asio::buffer(buffer.data(), buffer.size()), ec);
    if (!ec) {
      if (n > 0) return LinkResult::success(n);
      return fail_io("read", EIO);
    }
    if (ec == boost::asio::error::eof) return fail_io("read", EIO);
    if (ec == boost::asio::error::would_block || ec == boost::asio::error::try_again) {
      if (rev & (POLLHUP | POLLERR)) return fail_io("read", EIO);
      if (left.count() <= 0) return LinkResult::success(0);
      continue;
    }
    if (ec == boost::asio::error::interrupted) continue;
    return fail_io("read", ec.value());
  }
}

LinkResult SerialLink::discard_input() {
  if (sticky_ != LinkStatus::Ok) return sticky_failure(sticky_, path_);
  const int fd = impl_->sd.native_handle();
  if (::tcflush(fd, TCIFLUSH) != 0 && is_vanish_errno(errno)) return fail_io("flush", errno);
  // tcflush does not reach bytes still inside a USB adapter or in flight on a pty: drain briefly.
  std::uint8_t scratch[256];
  for (int i = 0; i < 64; ++i) {
    boost::system::error_code ec;
    const std::size_t n = impl_->sd.read_some(boost::asio::buffer(scratch), ec);
    if (ec == boost::asio::error::would_block || ec == boost::asio::error::try_again) break;
    if (ec == boost::asio::error::eof || (!ec && n == 0)) return fail_io("flush", EIO);
    if (ec == boost::asio::error::interrupted) continue;
    if (ec) return fail_io("flush", ec.value());
  }
  return LinkResult::success();
}

std::string SerialLink::describe() const {
  std::string s = path_;
  if (line_.is_pty) {
    s += " (pseudo-tty, nominal " + std::to_string(baud_) + " baud)";
  } else {
    s += " @ " + std::to_string(baud_) + " baud";
    if (line_.latency_timer_ms) s += " (FTDI latency timer " + std::to_string(*line_.latency_timer_ms) + " ms)";
  }
  if (!is_open()) s += " [closed]";
  return s;
}

}  // namespace darwin::hil
