#include "server.hpp"

#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/packet.hpp"

namespace darwin::sim::app {

namespace asio = boost::asio;
using namespace std::chrono_literals;

namespace {
constexpr std::size_t kBacklogLimit = 1 << 20;  // replies nobody reads are dropped beyond this
constexpr auto kClientPoll = 5ms;          // without inotify
constexpr auto kClientPollFallback = 50ms; // with it: only a safety net
}  // namespace

Server::Server(asio::io_context& io, Bus& bus, int fd, hil::PtyOffer* pty, const SimOptions& options,
               std::function<std::optional<int>()> on_plant_step)
    : io_(io), bus_(bus), fd_(fd), pty_(pty), options_(options), on_plant_step_(std::move(on_plant_step)),
      sd_(io, fd), reply_timer_(io), poll_timer_(io), plant_timer_(io), signals_(io, SIGINT, SIGTERM) {
  serial_bps_ = options.serial_baud;
  seen_steps_ = bus_.stats().plant_steps;
}

Server::~Server() {
  sd_.release();  // the fd belongs to the PtyOffer / main
}

BusTime Server::now() {
  return std::chrono::duration_cast<BusTime>(std::chrono::steady_clock::now().time_since_epoch());
}

int Server::run() {
  signals_.async_wait([this](const boost::system::error_code& ec, int) {
    if (!ec) stop(0);
  });
  if (pty_ && pty_->hung_up()) {
    connected_ = false;
    poll_for_client();
  } else {
    start_read();
  }
  if (options_.clock == ClockKind::Realtime) {
    last_tick_ = std::chrono::steady_clock::now();
    plant_timer_.expires_at(last_tick_);
    plant_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) plant_tick();
    });
  }
  io_.run();
  return exit_code_;
}

Server::LockstepSpan Server::lockstep_span() const {
  if (!first_period_ || !last_period_) return {};
  return {last_period_->second - first_period_->second,
          std::chrono::duration<double>(last_period_->first - first_period_->first).count()};
}

void Server::stop(int code) {
  if (stopped_) return;
  stopped_ = true;
  exit_code_ = code;
  io_.stop();
}

void Server::fatal(const std::string& message) {
  std::cerr << "darwin-sim: error: " << message << "\n";
  stop(1);
}

void Server::start_read() {
  if (reading_ || stopped_) return;
  reading_ = true;
  sd_.async_wait(asio::posix::descriptor::wait_read, [this](const boost::system::error_code& ec) {
    reading_ = false;
    if (ec) {
      if (ec != asio::error::operation_aborted) fatal(std::string("waiting for input: ") + ec.message());
      return;
    }
    on_readable();
  });
}

void Server::on_readable() {
  for (;;) {
    const ssize_t n = ::read(fd_, rx_.data(), rx_.size());
    if (n > 0) {
      feed(rx_.data(), static_cast<std::size_t>(n));
      if (stopped_) return;
      continue;
    }
    const int err = n < 0 ? errno : 0;
    if (n < 0 && (err == EAGAIN || err == EWOULDBLOCK)) {
      start_read();
      return;
    }
    if (n < 0 && err == EINTR) continue;
    if (pty_) {  // EIO / EOF: the last client closed the slave
      client_gone();
      return;
    }
    fatal(options_.serial_device + ": " + (n == 0 ? std::string("end of file") : std::strerror(err)) +
          " (device vanished?)");
    return;
  }
}

void Server::feed(const std::uint8_t* data, std::size_t n) {
  out_.clear();
  const BusTime t = now();
  bus_.receive(std::span<const std::uint8_t>(data, n), t, out_);
  deliver(out_, t);
  if (bus_.stats().plant_steps != seen_steps_) {
    // Only a lockstep BULK_READ steps the plant from here.
    if (!first_period_) first_period_.emplace(t, seen_steps_);
    last_period_.emplace(t, seen_steps_);
    after_steps();
  }
  if (!pty_ && bus_.host_bps() != serial_bps_) apply_host_baud();
}

void Server::deliver(const BusOutput& out, BusTime t) {
  // Packets due now go out in one write (a 21-device BULK_READ is one syscall, not 21).
  std::size_t run_start = 0, run_size = 0;
  auto flush_run = [&] {
    if (run_size) write_bytes(out.bytes().data() + run_start, run_size);
    run_size = 0;
  };
  for (const auto& p : out.packets()) {
    const auto bytes = out.bytes(p);
    if (options_.verbose)
      std::cerr << "tx " << protocols::to_hex(bytes) << (p.at > t ? " (scheduled)" : "") << "\n";
    if (!connected_) continue;
    if (p.at <= t && pending_.empty()) {
      if (run_size && run_start + run_size != p.offset) flush_run();
      if (!run_size) run_start = p.offset;
      run_size += p.size;
    } else {
      flush_run();
      pending_.emplace(p.at, protocols::Bytes(bytes.begin(), bytes.end()));
    }
  }
  flush_run();
  if (!pending_.empty()) arm_reply_timer();
}

void Server::arm_reply_timer() {
  const auto at = std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(pending_.begin()->first));
  reply_timer_.expires_at(at);
  reply_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) on_reply_timer();
  });
}

void Server::on_reply_timer() {
  const BusTime t = now();
  while (!pending_.empty() && pending_.begin()->first <= t) {
    const auto& b = pending_.begin()->second;
    if (connected_) write_bytes(b.data(), b.size());
    pending_.erase(pending_.begin());
  }
  if (!pending_.empty()) arm_reply_timer();
}

void Server::write_bytes(const std::uint8_t* data, std::size_t n) {
  if (!backlog_.empty() || writing_) {
    if (backlog_.size() + n > kBacklogLimit) return;  // nobody is reading; keep memory bounded
    backlog_.insert(backlog_.end(), data, data + n);
    return;
  }
  while (n > 0) {
    const ssize_t w = ::write(fd_, data, n);
    if (w > 0) {
      data += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      backlog_.insert(backlog_.end(), data, data + n);
      flush_backlog();
      return;
    }
    if (pty_) return;  // client vanished under us; the read side notices
    fatal(options_.serial_device + ": write failed: " + std::strerror(errno));
    return;
  }
}

void Server::flush_backlog() {
  if (writing_ || backlog_.empty()) return;
  writing_ = true;
  sd_.async_wait(asio::posix::descriptor::wait_write, [this](const boost::system::error_code& ec) {
    writing_ = false;
    if (ec) return;
    while (!backlog_.empty()) {
      std::uint8_t chunk[4096];
      const std::size_t n = std::min(backlog_.size(), sizeof chunk);
      std::copy_n(backlog_.begin(), n, chunk);
      const ssize_t w = ::write(fd_, chunk, n);
      if (w > 0) {
        backlog_.erase(backlog_.begin(), backlog_.begin() + w);
        continue;
      }
      if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
      backlog_.clear();
      return;
    }
    flush_backlog();
  });
}

void Server::client_gone() {
  connected_ = false;
  pending_.clear();
  backlog_.clear();
  reply_timer_.cancel();
  pty_->discard_unread_output();  // stale replies must not greet the next client
  if (options_.verbose) std::cerr << "darwin-sim: client closed " << pty_->slave_path() << "\n";
  poll_for_client();
}

void Server::poll_for_client() {
  // Wait for the next open() of the slave (inotify), with a slow timer as a fallback (no inotify, or
  // an open that raced the check below).
  if (!open_events_ && pty_->open_events_fd() >= 0) {
    const int fd = ::dup(pty_->open_events_fd());
    if (fd >= 0) open_events_.emplace(io_, fd);
  }
  // One wait at a time: a handler of an older wait (already queued when it was cancelled) is ignored.
  const unsigned generation = ++client_wait_;
  auto check = [this, generation](const boost::system::error_code& ec) {
    if (ec || stopped_ || connected_ || generation != client_wait_) return;
    poll_timer_.cancel();
    if (open_events_) open_events_->cancel();
    pty_->drain_open_events();
    if (pty_->hung_up()) {
      // Bytes a short-lived client left behind still reach the bus (their replies are dropped).
      for (;;) {
        const ssize_t n = ::read(fd_, rx_.data(), rx_.size());
        if (n <= 0) break;
        feed(rx_.data(), static_cast<std::size_t>(n));
      }
      poll_for_client();
      return;
    }
    connected_ = true;
    if (options_.verbose) std::cerr << "darwin-sim: client opened " << pty_->slave_path() << "\n";
    start_read();
  };
  poll_timer_.expires_after(open_events_ ? kClientPollFallback : kClientPoll);
  poll_timer_.async_wait([check](const boost::system::error_code& ec) {
    if (ec != boost::asio::error::operation_aborted) check({});
  });
  if (open_events_)
    open_events_->async_wait(boost::asio::posix::descriptor::wait_read, [check](const boost::system::error_code& ec) {
      if (ec != boost::asio::error::operation_aborted) check({});
    });
}

void Server::plant_tick() {
  const auto t = std::chrono::steady_clock::now();
  const double dt = std::min(std::chrono::duration<double>(t - last_tick_).count(), 0.05);
  last_tick_ = t;
  bus_.advance(dt);
  after_steps();
  if (stopped_) return;
  plant_timer_.expires_at(plant_timer_.expiry() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                       std::chrono::duration<double>(options_.realtime_step_s)));
  if (plant_timer_.expiry() < t) plant_timer_.expires_at(t);  // fell behind: do not try to catch up
  plant_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) plant_tick();
  });
}

void Server::after_steps() {
  seen_steps_ = bus_.stats().plant_steps;
  if (!on_plant_step_) return;
  if (const auto code = on_plant_step_()) stop(*code);
}

void Server::apply_host_baud() {
  // CM730 BAUD_RATE written: both UARTs switch right after the status packet went out.
  ::tcdrain(fd_);
  serial_bps_ = bus_.host_bps();
  hil::SerialOptions so;
  so.exclusive = false;
  so.check_latency_timer = false;
  so.diagnostics = [](std::string_view) {};
  const auto r = hil::configure_serial_line(fd_, serial_bps_, so, options_.serial_device);
  if (!r.ok()) std::cerr << "darwin-sim: warning: cannot switch " << options_.serial_device << " to " << serial_bps_
                         << " bit/s: " << r.message << "\n";
}

}  // namespace darwin::sim::app
