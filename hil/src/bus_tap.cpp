#include "darwin/hil/bus_tap.hpp"

#include <poll.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "darwin/hil/recorded_packets.hpp"

namespace darwin::hil {

namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

constexpr milliseconds kWaitForClient{1};  // poll period while the offered pty has no client yet:
                                           // the most its first request is held up
constexpr milliseconds kIdlePoll{100};     // upper bound on noticing a stop request
constexpr microseconds kForwardTimeout{1'000'000};
constexpr std::size_t kChunk = 4096;

// Counts one direction's packets for the summary, by the rules of split_packets.
class Counter {
 public:
  explicit Counter(Direction d) : stream_(d) {}
  void add(std::span<const std::uint8_t> bytes, TapCounts& c) {
    c.bytes += bytes.size();
    ++c.chunks;
    stream_.feed(bytes, [&](PacketStream::Item& item) {
      if (item.frame) ++c.packets;
      else c.undecodable_bytes += item.bytes.size();
    });
  }
  // A packet that will never be completed is not a packet.
  void give_up_partial(TapCounts& c) { c.undecodable_bytes += stream_.give_up_partial().size(); }

 private:
  PacketStream stream_;
};

class Tap {
 public:
  Tap(const TapSide& host, const TapSide& robot, RecordingWriter& rec, std::int64_t start_ns)
      : host_(host), robot_(robot), rec_(rec), start_ns_(start_ns) {
    host_present_ = !host_.offer;
  }

  TapResult run(const volatile std::sig_atomic_t& stop) {
    while (!done_) {
      if (stop) {
        end(TapEnding::Interrupted, "interrupted");
        break;
      }
      if (!host_present_) host_present_ = client_arrived();
      std::array<pollfd, 2> fds{pollfd{robot_.poll_fd, POLLIN, 0}, pollfd{host_.poll_fd, POLLIN, 0}};
      const nfds_t n = host_present_ ? 2 : 1;
      const int pr = ::poll(fds.data(), n, static_cast<int>((host_present_ ? kIdlePoll : kWaitForClient).count()));
      if (pr < 0) {
        if (errno == EINTR) continue;
        end(TapEnding::LinkFailed, std::string("poll failed: ") + std::strerror(errno));
        break;
      }
      // Robot first: a reply is what a waiting host needs soonest.
      if (fds[0].revents) pump(robot_, host_, Direction::RobotToHost);
      if (!done_ && n == 2 && fds[1].revents) {
        if (host_.offer && !(fds[1].revents & POLLIN))
          host_closed();
        else
          pump(host_, robot_, Direction::HostToRobot);
      }
    }
    host_count_.give_up_partial(result_.host_to_robot);
    robot_count_.give_up_partial(result_.robot_to_host);
    result_.end_ns = monotonic_ns() - start_ns_;
    return result_;
  }

 private:
  // The offered pty's master stops polling POLLHUP once a client opened the slave; a client that
  // wrote and left before we looked has left bytes behind (POLLIN).
  bool client_arrived() const {
    pollfd p{host_.poll_fd, POLLIN, 0};
    if (::poll(&p, 1, 0) < 0) return false;
    return (p.revents & POLLIN) || !(p.revents & POLLHUP);
  }
  void host_closed() { end(TapEnding::HostHungUp, "host hung up: " + host_.offer->link_path() + " was closed by its client"); }

  static TapEnding hang_up_of(Direction from) {
    return from == Direction::HostToRobot ? TapEnding::HostHungUp : TapEnding::RobotHungUp;
  }
  static const char* name_of(TapEnding e) { return e == TapEnding::HostHungUp ? "host" : "robot"; }

  void end(TapEnding e, std::string message) {
    done_ = true;
    result_.ending = e;
    result_.message = std::move(message);
  }

  void link_failed(TapEnding side, const LinkResult& r) {
    if (r.status == LinkStatus::Disconnected)
      end(side, std::string(name_of(side)) + " hung up: " + r.message);
    else
      end(TapEnding::LinkFailed, std::string(name_of(side)) + " side: " + r.message);
  }

  void pump(const TapSide& from, const TapSide& to, Direction d) {
    const TapEnding from_side = hang_up_of(d);
    const TapEnding to_side = d == Direction::HostToRobot ? TapEnding::RobotHungUp : TapEnding::HostHungUp;
    const LinkResult r = from.link->read_some(buffer_, microseconds(0));
    if (!r.ok()) {
      if (from.offer && r.status == LinkStatus::Disconnected)
        host_closed();
      else
        link_failed(from_side, r);
      return;
    }
    if (r.bytes == 0) return;
    const auto t = monotonic_ns() - start_ns_;
    const auto chunk = std::span<const std::uint8_t>(buffer_.data(), r.bytes);
    // Forward first, record after: the tap must add as little as possible to the round trip. Bytes
    // for a host that has not opened the offered pty yet have nowhere to go; they are still recorded.
    LinkResult w = LinkResult::success();
    if (!to.offer || host_present_) w = to.link->write_all(chunk, kForwardTimeout);
    std::string error;
    if (!rec_.append(t, d, chunk, error)) {
      end(TapEnding::RecordingFailed, error);
      return;
    }
    if (d == Direction::HostToRobot) {
      robot_count_.give_up_partial(result_.robot_to_host);  // the host flushes its input before it sends
      if (t - last_host_ns_ > kInterByteTimeoutNs) host_count_.give_up_partial(result_.host_to_robot);
      last_host_ns_ = t;
      host_count_.add(chunk, result_.host_to_robot);
    } else {
      robot_count_.add(chunk, result_.robot_to_host);
    }
    if (!w.ok()) {
      if (to.offer && w.status == LinkStatus::Disconnected)
        host_closed();
      else
        link_failed(to_side, w);
    }
  }

  const TapSide& host_;
  const TapSide& robot_;
  RecordingWriter& rec_;
  std::int64_t start_ns_;
  bool host_present_ = false;
  bool done_ = false;
  std::int64_t last_host_ns_ = 0;
  std::array<std::uint8_t, kChunk> buffer_{};
  Counter host_count_{Direction::HostToRobot}, robot_count_{Direction::RobotToHost};
  TapResult result_;
};

}  // namespace

TapResult run_tap(const TapSide& host, const TapSide& robot, RecordingWriter& recording, std::int64_t start_ns,
                  const volatile std::sig_atomic_t& stop) {
  Tap tap(host, robot, recording, start_ns);
  return tap.run(stop);
}

}  // namespace darwin::hil
