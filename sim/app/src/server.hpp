#pragma once
// The darwin-sim event loop (Boost.Asio, one thread): bytes from the pty master or serial port go into
// the Bus with their arrival time (steady clock); replies are written at their scheduled time; the
// realtime clock steps the plant on a timer. A pty client may open, close and reopen the slave at any
// time: when the last client closes, the master hangs up (EIO); we then discard unread replies and poll
// every 5 ms until a client is back.
#include <utility>  // Boost 1.74 asio/awaitable.hpp needs std::exchange under C++20
#include <boost/asio.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "darwin/hil/pty_offer.hpp"
#include "darwin/sim/bus/bus.hpp"
#include "options.hpp"

namespace darwin::sim::app {

class Server {
 public:
  // `pty` null for a serial port. `on_plant_step` runs after every plant step (lockstep or realtime);
  // returning an exit code stops the server.
  Server(boost::asio::io_context& io, Bus& bus, int fd, hil::PtyOffer* pty, const SimOptions& options,
         std::function<std::optional<int>()> on_plant_step);
  ~Server();

  // Runs until SIGINT/SIGTERM (exit 0), a fatal I/O error (1) or on_plant_step's code.
  int run();

  // Lockstep: wall-clock time between the first and the last BULK_READ that advanced the plant, and
  // the periods in between (darwin-sim's exit line: what a lockstep period costs, physics included).
  struct LockstepSpan {
    std::uint64_t periods = 0;
    double wall_s = 0;
  };
  LockstepSpan lockstep_span() const;

 private:
  static BusTime now();
  void start_read();
  void on_readable();
  void feed(const std::uint8_t* data, std::size_t n);
  void deliver(const BusOutput& out, BusTime t);
  void write_bytes(const std::uint8_t* data, std::size_t n);
  void flush_backlog();
  void arm_reply_timer();
  void on_reply_timer();
  void client_gone();
  void poll_for_client();
  void plant_tick();
  void after_steps();
  void stop(int code);
  void fatal(const std::string& message);
  void apply_host_baud();

  boost::asio::io_context& io_;
  Bus& bus_;
  int fd_;
  hil::PtyOffer* pty_;
  const SimOptions& options_;
  std::function<std::optional<int>()> on_plant_step_;
  boost::asio::posix::stream_descriptor sd_;
  boost::asio::steady_timer reply_timer_, poll_timer_, plant_timer_;
  // The pty's open events (PtyOffer::open_events_fd): a new client is seen at once, not at the next poll.
  std::optional<boost::asio::posix::stream_descriptor> open_events_;
  unsigned client_wait_ = 0;
  boost::asio::signal_set signals_;

  bool connected_ = true;
  bool writing_ = false;
  bool reading_ = false;
  std::array<std::uint8_t, 4096> rx_{};
  BusOutput out_;
  std::multimap<BusTime, protocols::Bytes> pending_;
  std::deque<std::uint8_t> backlog_;
  std::uint64_t seen_steps_ = 0;
  std::optional<std::pair<BusTime, std::uint64_t>> first_period_, last_period_;  // arrival, steps before
  std::chrono::steady_clock::time_point last_tick_;
  std::uint32_t serial_bps_ = 0;
  int exit_code_ = 0;
  bool stopped_ = false;
};

}  // namespace darwin::sim::app
