#include "pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace darwin::sim::app {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

std::string read_link(const std::string& path) {
  char buf[4096];
  const ssize_t n = ::readlink(path.c_str(), buf, sizeof buf - 1);
  if (n < 0) return {};
  return std::string(buf, static_cast<std::size_t>(n));
}

const char* kind_of(mode_t m) {
  if (S_ISREG(m)) return "a regular file";
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a symlink";
}

// Clears the way for our symlink or throws.
void prepare_link_path(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw std::runtime_error("--pty " + path + ": cannot inspect it: " + errno_text(errno));
  }
  if (!S_ISLNK(st.st_mode))
    throw std::runtime_error("--pty " + path + ": refusing to replace it: it is " + kind_of(st.st_mode) +
                             ", not a darwin-sim pty symlink");
  const std::string target = read_link(path);
  if (target.rfind("/dev/pts/", 0) != 0)
    throw std::runtime_error("--pty " + path + ": refusing to replace it: it is a symlink to '" + target +
                             "', not to a /dev/pts entry");
  struct stat tst {};
  if (::stat(target.c_str(), &tst) == 0)
    throw std::runtime_error("--pty " + path + ": refusing to replace it: it points to " + target +
                             ", which is a live pty (another darwin-sim running?); remove it if you are sure");
  if (::unlink(path.c_str()) != 0)
    throw std::runtime_error("--pty " + path + ": cannot remove the stale symlink: " + errno_text(errno));
}

}  // namespace

PtyEndpoint::PtyEndpoint(std::string link_path) : link_(std::move(link_path)) {
  prepare_link_path(link_);
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0) throw std::runtime_error("posix_openpt failed: " + errno_text(errno));
  char name[256];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 || ::ptsname_r(master_, name, sizeof name) != 0) {
    const int err = errno;
    ::close(master_);
    throw std::runtime_error("cannot set up the pty slave: " + errno_text(err));
  }
  slave_ = name;
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  // Raw mode lives in the slave's termios, which persists while we hold the master: set it once.
  const int s = ::open(slave_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (s < 0) {
    const int err = errno;
    ::close(master_);
    throw std::runtime_error("cannot open " + slave_ + ": " + errno_text(err));
  }
  termios t{};
  ::tcgetattr(s, &t);
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, B1000000);
  ::cfsetospeed(&t, B1000000);
  ::tcsetattr(s, TCSANOW, &t);
  ::close(s);
  if (::symlink(slave_.c_str(), link_.c_str()) != 0) {
    const int err = errno;
    ::close(master_);
    throw std::runtime_error("--pty " + link_ + ": cannot create the symlink: " + errno_text(err));
  }
  linked_ = true;
}

PtyEndpoint::~PtyEndpoint() {
  remove_link();
  if (master_ >= 0) ::close(master_);
}

void PtyEndpoint::remove_link() {
  if (!linked_) return;
  linked_ = false;
  if (read_link(link_) == slave_) ::unlink(link_.c_str());
}

bool PtyEndpoint::hung_up() const {
  pollfd p{master_, POLLIN, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) != 0;
}

void PtyEndpoint::discard_unread_output() {
  ::tcflush(master_, TCOFLUSH);
  // Bytes that already reached the slave's line discipline survive the client's close (the tty lives
  // on with our master): flush them from the slave side too. Our short open does not count as a client:
  // the master is hung up again as soon as we close.
  const int s = ::open(slave_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (s >= 0) {
    ::tcflush(s, TCIFLUSH);
    ::close(s);
  }
}

}  // namespace darwin::sim::app
