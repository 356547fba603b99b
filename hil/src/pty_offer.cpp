#include "darwin/hil/pty_offer.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace darwin::hil {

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

LinkResult refuse(const std::string& path, const std::string& why, int err = EEXIST) {
  return LinkResult::failure(LinkStatus::ConfigFailed, "--pty " + path + ": " + why, err);
}

// Clears the way for our symlink: nothing there, or a stale pty symlink (removed).
LinkResult prepare_link_path(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return LinkResult::success();
    return refuse(path, "cannot inspect it: " + errno_text(errno), errno);
  }
  if (!S_ISLNK(st.st_mode))
    return refuse(path, std::string("refusing to replace it: it is ") + kind_of(st.st_mode) + ", not a pty symlink");
  const std::string target = read_link(path);
  if (target.rfind("/dev/pts/", 0) != 0)
    return refuse(path, "refusing to replace it: it is a symlink to '" + target + "', not to a /dev/pts entry");
  struct stat tst {};
  if (::stat(target.c_str(), &tst) == 0)
    return refuse(path, "refusing to replace it: it points to " + target +
                            ", which is a live pty (another darwin-sim or dxl tap running?); remove it if you are sure");
  if (::unlink(path.c_str()) != 0) return refuse(path, "cannot remove the stale symlink: " + errno_text(errno), errno);
  return LinkResult::success();
}

}  // namespace

class PtyOffer::MasterLink final : public ByteLink {
 public:
  explicit MasterLink(const PtyOffer& offer) : offer_(offer) {}

  LinkResult write_all(std::span<const std::uint8_t> bytes, std::chrono::microseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(offer_.master_, bytes.data() + done, bytes.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN) return gone("write", errno);
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        LinkResult r = LinkResult::failure(LinkStatus::WriteTimeout,
                                           offer_.link_ + ": write timed out (the client does not read)", EAGAIN);
        r.bytes = done;
        return r;
      }
      pollfd p{offer_.master_, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(left.count()));
    }
    return LinkResult::success(done);
  }

  LinkResult read_some(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) override {
    if (buffer.empty()) return LinkResult::success(0);
    pollfd p{offer_.master_, POLLIN, 0};
    const timespec ts{static_cast<time_t>(timeout.count() / 1'000'000), static_cast<long>(timeout.count() % 1'000'000) * 1000};
    const int pr = ::ppoll(&p, 1, &ts, nullptr);
    if (pr < 0) return errno == EINTR ? LinkResult::success(0) : gone("read", errno);
    if (pr == 0) return LinkResult::success(0);
    const ssize_t n = ::read(offer_.master_, buffer.data(), buffer.size());
    if (n > 0) return LinkResult::success(static_cast<std::size_t>(n));
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return LinkResult::success(0);
    return gone("read", n < 0 ? errno : EIO);
  }

  LinkResult discard_input() override {
    ::tcflush(offer_.master_, TCIFLUSH);
    return LinkResult::success();
  }
  std::uint32_t baud() const override { return 1'000'000; }
  bool baud_is_nominal() const override { return true; }
  std::string describe() const override { return offer_.link_ + " -> " + offer_.slave_ + " (offered pseudo-tty)"; }

 private:
  LinkResult gone(const char* what, int err) const {
    if (err == EIO || err == ENXIO || err == EPIPE)
      return LinkResult::failure(LinkStatus::Disconnected,
                                 offer_.link_ + ": the client closed it (no process has " + offer_.slave_ + " open)", err);
    return LinkResult::failure(LinkStatus::IoError, offer_.link_ + ": " + what + " failed: " + errno_text(err), err);
  }
  const PtyOffer& offer_;
};

PtyOffer::PtyOffer() : link_impl_(std::make_unique<MasterLink>(*this)) {}

ByteLink& PtyOffer::link() { return *link_impl_; }

PtyOffer::OpenResult PtyOffer::open(const std::string& link_path) {
  OpenResult out;
  out.status = prepare_link_path(link_path);
  if (!out.status.ok()) return out;
  std::unique_ptr<PtyOffer> p(new PtyOffer);
  p->link_ = link_path;
  p->master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (p->master_ < 0) {
    out.status = LinkResult::failure(LinkStatus::IoError, "posix_openpt failed: " + errno_text(errno), errno);
    return out;
  }
  char name[256];
  if (::grantpt(p->master_) != 0 || ::unlockpt(p->master_) != 0 || ::ptsname_r(p->master_, name, sizeof name) != 0) {
    out.status = LinkResult::failure(LinkStatus::IoError, "cannot set up the pty slave: " + errno_text(errno), errno);
    return out;
  }
  p->slave_ = name;
  ::fcntl(p->master_, F_SETFD, FD_CLOEXEC);
  // Raw mode lives in the slave's termios, which persists while we hold the master: set it once.
  // Opening and closing the slave also leaves the master hung up until a real client arrives.
  const int s = ::open(p->slave_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (s < 0) {
    out.status = LinkResult::failure(LinkStatus::IoError, "cannot open " + p->slave_ + ": " + errno_text(errno), errno);
    return out;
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
  // Client arrival without polling: every open() of the slave queues an event here. Watched before
  // the symlink exists, so no client can open it unseen.
  p->inotify_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (p->inotify_ >= 0 && ::inotify_add_watch(p->inotify_, p->slave_.c_str(), IN_OPEN) < 0) {
    ::close(p->inotify_);
    p->inotify_ = -1;
  }
  if (::symlink(p->slave_.c_str(), link_path.c_str()) != 0) {
    out.status = refuse(link_path, "cannot create the symlink: " + errno_text(errno), errno);
    return out;
  }
  p->linked_ = true;
  out.offer = std::move(p);
  out.status = LinkResult::success();
  return out;
}

PtyOffer::~PtyOffer() {
  remove_link();
  if (inotify_ >= 0) ::close(inotify_);
  if (master_ >= 0) ::close(master_);
}

void PtyOffer::drain_open_events() const {
  if (inotify_ < 0) return;
  alignas(inotify_event) char buf[4096];
  while (::read(inotify_, buf, sizeof buf) > 0) {
  }
}

void PtyOffer::remove_link() {
  if (!linked_) return;
  linked_ = false;
  if (read_link(link_) == slave_) ::unlink(link_.c_str());
}

bool PtyOffer::hung_up() const {
  pollfd p{master_, POLLIN, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) != 0;
}

void PtyOffer::discard_unread_output() {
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

}  // namespace darwin::hil
