#include "darwin/view/view_server.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <span>
#include <sstream>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "darwin/view/log_table.hpp"
#include "darwin/view/servo_map.hpp"
#include "json.hpp"

namespace darwin::view {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

double wall_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void say(const std::string& line) {
  std::fprintf(stderr, "darwin-view: %s\n", line.c_str());
  std::fflush(stderr);
}

// Binary row message: u32 kind (1 ground truth, 2 darwin-walk), u32 columns, u32 rows, u32 index of the
// first row, f64 wall-clock ms (Unix epoch) when the server read the rows, then rows x columns f64,
// row-major, little-endian (the page's Float64Array at offset 24).
constexpr std::size_t kRowHeaderBytes = 24;

std::shared_ptr<const std::string> row_message(LogKind kind, std::size_t columns, const double* values, std::size_t rows,
                                               std::size_t first_row, double read_ms) {
  auto out = std::make_shared<std::string>();
  out->resize(kRowHeaderBytes + rows * columns * sizeof(double));
  const std::uint32_t head[4] = {kind == LogKind::Truth ? 1u : 2u, static_cast<std::uint32_t>(columns),
                                 static_cast<std::uint32_t>(rows), static_cast<std::uint32_t>(first_row)};
  std::memcpy(out->data(), head, sizeof head);
  std::memcpy(out->data() + 16, &read_ms, sizeof read_ms);
  if (rows) std::memcpy(out->data() + kRowHeaderBytes, values, rows * columns * sizeof(double));
  return out;
}

const char* log_key(LogKind kind) { return kind == LogKind::Truth ? "truth" : "walk"; }

std::string columns_json(LogKind kind) {
  std::string out = "[";
  const auto& cols = schema(kind).columns;
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + json::quote(cols[i]);
  return out + "]";
}

std::string servos_json() {
  std::string out = "[";
  for (std::size_t i = 0; i < kServoJoints.size(); ++i) {
    const auto& s = kServoJoints[i];
    out += (i ? "," : "");
    out += "{\"id\":" + std::to_string(s.id) + ",\"servo\":" + json::quote(s.servo) + ",\"column\":" +
           json::quote("q_" + std::string(s.servo)) + ",\"joint\":" + json::quote(s.joint) + ",\"sign\":" +
           json::number(s.sign) + ",\"offset\":" + json::number(s.offset_rad) + "}";
  }
  return out + "]";
}

bool read_file(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

std::string content_type(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::size_t n = std::strlen(e);
    return path.size() >= n && path.compare(path.size() - n, n, e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".map") || ends(".json")) return "application/json";
  if (ends(".urdf") || ends(".xml")) return "application/xml";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  return "application/octet-stream";
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

class WsSession;

// Everything the page is told, kept so that a page opened (or reloaded) later gets it all.
class Hub {
 public:
  Hub(net::io_context& io, const ViewOptions& o) : io_(io), options_(o), timer_(io) {
    logs_.push_back(std::make_unique<Log>(o.truth_path, LogKind::Truth));
    if (!o.walk_path.empty()) logs_.push_back(std::make_unique<Log>(o.walk_path, LogKind::Walk));
    if (o.walk_offset_s) {
      walk_offset_ = *o.walk_offset_s;
      walk_offset_source_ = "option";
    }
  }

  // Replay: read the files whole, now. Live: the first read; the timer does the rest.
  void start() {
    for (auto& log : logs_) {
      const auto t0 = std::chrono::steady_clock::now();
      read(*log);
      log->read_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    // What is there already (all of it in a replay): the offset from the joint angles.
    if (logs_.size() > 1 && walk_offset_source_ != "option" && logs_[1]->pending.rows.rows > 0) {
      std::vector<double> truth = logs_[0]->values, walk = logs_[1]->values;
      truth.insert(truth.end(), logs_[0]->pending.rows.values.begin(), logs_[0]->pending.rows.values.end());
      walk.insert(walk.end(), logs_[1]->pending.rows.values.begin(), logs_[1]->pending.rows.values.end());
      if (const auto shift = command_shift(truth, walk)) {
        walk_offset_ = *shift;
        walk_offset_source_ = "joint angles";
      }
    }
    for (auto& log : logs_) publish(*log);
    report_problems();
    if (!options_.live) {
      for (auto& log : logs_) {
        const std::string problem = log->follower.finish();
        if (!problem.empty() && problem != log->reported) report("error", problem);
        log->state = log->follower.state() == LogFollower::State::Rows && problem.empty() ? "loaded" : "damaged";
        if (log->rows) {
          // darwin-walk's rows are placed by t_run (column 1), the ground truth's by t.
          const std::size_t c = log->kind == LogKind::Walk && std::isfinite(log->values[1]) ? 1 : 0;
          say(log->follower.path() + ": " + std::to_string(log->rows) + " rows, " + (c ? "t_run " : "t ") +
              fixed(log->values[c]) + " .. " + fixed(log->values[(log->rows - 1) * log->width() + c]) + " s (read in " +
              fixed(log->read_ms, 0) + " ms)");
        }
      }
    } else {
      for (auto& log : logs_) {
        update_state(*log);
        say("following " + log->follower.path() + " (" + kind_name(log->kind) + "): " +
            (log->follower.state() == LogFollower::State::Missing ? "waiting for it to appear"
                                                                  : std::to_string(log->rows) + " rows so far"));
      }
      arm_timer();
    }
    if (logs_.size() > 1 && logs_[1]->rows)
      say("darwin-walk t_run + " + fixed(walk_offset_, 3) + " s = ground-truth t (" + offset_reason() + ")");
  }

  void join(const std::shared_ptr<WsSession>& s);
  void leave(WsSession* s) {
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it)
      if (it->get() == s) {
        sessions_.erase(it);
        return;
      }
  }

  // A problem that is not about one log (the page bundle, the URDF).
  void report(const std::string& level, const std::string& text) {
    say(level + ": " + text);
    std::string m = "{\"type\":\"message\",\"level\":" + json::quote(level) + ",\"text\":" +
                    json::quote("darwin-view: " + level + ": " + text) + "}";
    messages_.push_back(m);
    if (level == "error") had_error_ = true;
    broadcast_text(m);
  }
  bool had_error() const { return had_error_; }
  void stop() { timer_.cancel(); }

 private:
  struct Log {
    Log(std::string path, LogKind k) : follower(std::move(path), k), kind(k) {}
    LogFollower follower;
    LogKind kind;
    std::vector<double> values;
    std::size_t rows = 0;
    std::vector<LogEvent> events;
    std::string state = "waiting";
    std::string reported;  // the last problem reported for it
    double read_ms = 0;
    LogFollower::PollResult pending;  // read, not yet published
    double pending_read_ms = 0;
    std::string problem;   // found by the last read, not reported yet
    std::size_t width() const { return schema(kind).columns.size(); }
  };

  static std::size_t walk_column(const std::string& name) {
    const auto& c = walk_schema().columns;
    return static_cast<std::size_t>(std::find(c.begin(), c.end(), name) - c.begin());
  }

  static std::string fixed(double v, int decimals = 2) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
  }

  void arm_timer() {
    timer_.expires_after(std::chrono::milliseconds(options_.live_interval_ms));
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      // darwin-walk's log first: every row of it read now was written after the ground-truth row of the
      // period before its own, which the read that follows then sees (estimate_walk_offset relies on it).
      for (auto it = logs_.rbegin(); it != logs_.rend(); ++it) read(**it);
      if (logs_.size() > 1) estimate_walk_offset();
      for (auto& log : logs_) publish(*log);
      report_problems();
      for (auto& log : logs_) update_state(*log);
      arm_timer();
    });
  }

  std::string offset_reason() const {
    if (walk_offset_source_ == "option") return "--walk-offset";
    if (walk_offset_source_ == "joint angles") return "from the commanded and the actual joint angles";
    if (walk_offset_source_ == "arrival") return "live: from when the rows of the two logs arrive";
    return "the lockstep pairing: no joint angles to estimate it from";
  }

  // Without --walk-offset, from the two logs: darwin-walk's t_run counts from its first bus period,
  // darwin-sim's t from its first BULK_READ (lockstep) or from darwin-walk's connection (realtime), which
  // start-up checks put seconds apart. The shift that lays darwin-walk's commanded servo angles (q_cmd_ID)
  // over darwin-sim's actual ones (q_NAME, servo_map.hpp) is the offset plus the servos' lag, which is one
  // period (measured on lockstep runs, where the offset is known: tests/hil/view). Searched on the period
  // grid over every shift the two logs overlap at; none if the robot did not move (no clear minimum).
  // Over darwin-walk rows [from, to) (all by default).
  std::optional<double> command_shift(const std::vector<double>& truth, const std::vector<double>& all_walk, std::size_t from = 0,
                                      std::size_t to = SIZE_MAX) const {
    const std::size_t tw = truth_schema().columns.size(), ww = walk_schema().columns.size();
    to = std::min(to, all_walk.size() / ww);
    if (from >= to) return std::nullopt;
    const std::span<const double> walk(all_walk.data() + from * ww, (to - from) * ww);
    const std::size_t nt = truth.size() / tw, nw = to - from;
    if (nt < 50 || nw < 50) return std::nullopt;
    const std::size_t t_run = walk_column("t_run"), q_cmd = walk_column("q_cmd_1");
    const auto& tc = truth_schema().columns;
    const std::size_t q = static_cast<std::size_t>(std::find(tc.begin(), tc.end(), "q_" + std::string(kServoJoints[0].servo)) - tc.begin());
    if (!std::isfinite(walk[t_run]) || !std::isfinite(walk[q_cmd])) return std::nullopt;
    std::vector<double> times(nt);
    for (std::size_t i = 0; i < nt; ++i) times[i] = truth[i * tw];
    const std::size_t stride = std::max<std::size_t>(1, nw / 400);
    auto cost = [&](double shift, std::size_t step) {
      double sum = 0;
      std::size_t n = 0, used = 0;
      for (std::size_t k = 0; k < nw; k += step, ++used) {
        const double t = walk[k * ww + t_run] + shift;
        if (t < times.front() - 0.005 || t > times.back() + 0.005) continue;
        std::size_t i = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), t) - times.begin());
        if (i == nt || (i > 0 && t - times[i - 1] < times[i] - t)) i = i == 0 ? 0 : i - 1;
        for (std::size_t j = 0; j < kServoJoints.size(); ++j) {
          const double d = truth[i * tw + q + j] - walk[k * ww + q_cmd + static_cast<std::size_t>(kServoJoints[j].id - 1)];
          if (std::isfinite(d)) sum += d * d, ++n;
        }
      }
      return n >= used * kServoJoints.size() / 2 ? sum / static_cast<double>(n) : INFINITY;
    };
    const double period = 0.01;
    const double lo = times.front() - walk[t_run], hi = times.back() - walk[(nw - 1) * ww + t_run];
    std::vector<std::pair<double, double>> costs;
    for (double s = std::floor(std::min(lo, hi) / period) * period; s <= std::max(lo, hi) + period / 2; s += period)
      if (const double c = cost(s, stride); std::isfinite(c)) costs.emplace_back(c, s);
    if (costs.size() < 3) return std::nullopt;
    std::vector<std::pair<double, double>> sorted = costs;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2].first;
    auto best = *std::min_element(costs.begin(), costs.end());
    for (double s = best.second - 3 * period; s <= best.second + 3.5 * period; s += period)  // every row near it
      if (const double c = cost(s, 1); c < best.first) best = {c, s};
    if (!(best.first < 0.25 * median)) return std::nullopt;  // standing still: every shift fits as well
    return std::round(best.second / period) * period - period;
  }

  // Live, without --walk-offset: each darwin-walk row is given the ground-truth time of its period as it
  // arrives. Until 50 rows are in, from the arrival: in a read that brought rows of both logs, truth t -
  // t_run of the newest rows is the offset less one period (darwin-walk writes a period's row during the
  // exchange that ends it, before darwin-sim writes that period's row) plus however much later the read
  // came; the smallest of these, plus one period, is taken (rough: tens of ms, more on a loaded machine).
  // Then, every 25 reads, from the joint angles over the last 200 rows (command_shift), and the rows from
  // there on are given the new time (a loaded machine stalls darwin-sim's realtime clock, so the offset may
  // drift); the page is told (message walk_time).
  void estimate_walk_offset() {
    if (walk_offset_source_ == "option") return;
    Log &truth = *logs_[0], &walk = *logs_[1];
    const auto& tr = truth.pending.rows;
    const auto& wr = walk.pending.rows;
    if (walk_offset_source_ != "joint angles" && tr.rows && wr.rows) {
      const double walk_t = wr.values[(wr.rows - 1) * walk.width() + walk_column("t_run")];
      const double truth_t = tr.values[(tr.rows - 1) * truth.width()];
      if (std::isfinite(walk_t) && std::isfinite(truth_t)) {
        arrival_min_ = std::min(arrival_min_, truth_t - walk_t);
        set_offset(arrival_min_ + 0.01, "arrival");
      }
    }
    if (++reads_since_shift_ < 25 || walk.rows < 50) return;
    reads_since_shift_ = 0;
    const std::size_t from = walk.rows > 200 ? walk.rows - 200 : 0;
    const auto shift = command_shift(truth.values, walk.values, from);
    if (!shift || (walk_offset_source_ == "joint angles" && std::abs(*shift - walk_offset_) < 5e-4)) return;
    const std::size_t retime_from = walk_offset_source_ == "joint angles" ? from : 0;
    set_offset(*shift, "joint angles");
    const std::size_t w = walk.width(), t_run = walk_column("t_run"), t_truth = walk_column("t_truth");
    for (std::size_t k = retime_from; k < walk.rows; ++k) walk.values[k * w + t_truth] = walk.values[k * w + t_run] + walk_offset_;
    broadcast_text("{\"type\":\"walk_time\",\"from\":" + std::to_string(retime_from) + ",\"offset\":" +
                   json::number(walk_offset_) + "}");
  }

  void set_offset(double offset, const char* source) {
    if (std::abs(offset - walk_offset_) < 5e-4 && walk_offset_source_ == source) return;
    walk_offset_ = offset;
    walk_offset_source_ = source;
    broadcast_text(offset_json());
  }

  std::string offset_json() const {
    return "{\"type\":\"offset\",\"walk_offset\":" + json::number(walk_offset_) + ",\"source\":" + json::quote(walk_offset_source_) + "}";
  }

  void update_state(Log& log) {
    std::string s;
    switch (log.follower.state()) {
      case LogFollower::State::Missing: s = "waiting"; break;
      case LogFollower::State::NoHeader: s = "waiting"; break;
      case LogFollower::State::Rows: s = "following"; break;
      case LogFollower::State::Failed: s = "damaged"; break;
    }
    if (s != log.state) {
      log.state = s;
      broadcast_text(status_json(log));
    }
  }

  std::string status_json(const Log& log) const {
    return std::string("{\"type\":\"status\",\"log\":\"") + log_key(log.kind) + "\",\"state\":" + json::quote(log.state) +
           ",\"rows\":" + std::to_string(log.rows) + "}";
  }

  std::string events_json(LogKind kind, const std::vector<LogEvent>& events, std::size_t from) const {
    std::string out = std::string("{\"type\":\"events\",\"log\":\"") + log_key(kind) + "\",\"events\":[";
    for (std::size_t i = from; i < events.size(); ++i) {
      out += (i > from ? "," : "");
      out += "[" + json::number(events[i].t) + "," + json::quote(events[i].kind) + "]";
    }
    return out + "]}";
  }

  void read(Log& log) {
    log.pending = log.follower.poll();
    log.pending_read_ms = wall_ms();
    LogFollower::PollResult& r = log.pending;
    if (r.restarted) {
      log.values.clear();
      log.rows = 0;
      log.events.clear();
      log.reported.clear();
      if (walk_offset_source_ != "option") {
        arrival_min_ = INFINITY;
        walk_offset_ = 0.01;
        walk_offset_source_ = "default";
      }
      say(log.follower.path() + ": the file was replaced or cut back (a new run?): starting over");
      broadcast_text(std::string("{\"type\":\"reset\",\"log\":\"") + log_key(log.kind) + "\"}");
    }
    if (!r.problem.empty() && r.problem != log.reported) log.problem = r.problem;
  }

  // The rows read: kept, and sent to every page (darwin-walk's with their ground-truth time).
  void publish(Log& log) {
    LogRows& rows = log.pending.rows;
    if (rows.rows == 0) return;
    if (log.kind == LogKind::Walk) {
      const std::size_t w = log.width(), t_run = walk_column("t_run"), t = walk_column("t"), t_truth = walk_column("t_truth");
      for (std::size_t k = 0; k < rows.rows; ++k) {
        const double base = std::isfinite(rows.values[k * w + t_run]) ? rows.values[k * w + t_run] : rows.values[k * w + t];
        rows.values[k * w + t_truth] = base + walk_offset_;
      }
    }
    const std::size_t first = log.rows;
    log.values.insert(log.values.end(), rows.values.begin(), rows.values.end());
    log.rows += rows.rows;
    broadcast_binary(row_message(log.kind, log.width(), rows.values.data(), rows.rows, first, log.pending_read_ms));
    if (!rows.events.empty()) {
      const std::size_t from = log.events.size();
      log.events.insert(log.events.end(), rows.events.begin(), rows.events.end());
      broadcast_text(events_json(log.kind, log.events, from));
    }
    log.pending = {};
  }

  // The problems the last polls found, one line each; the two logs the wrong way round are one line.
  void report_problems() {
    if (logs_.size() == 2 && logs_[0]->follower.other_kind() && logs_[1]->follower.other_kind() &&
        (!logs_[0]->problem.empty() || !logs_[1]->problem.empty())) {
      for (auto& log : logs_) {
        if (!log->problem.empty()) log->reported = log->problem;
        log->problem.clear();
      }
      report("error", logs_[0]->follower.path() + " is darwin-walk's log and " + logs_[1]->follower.path() +
                          " the ground truth: the ground truth comes first (darwin-view TRUTH.csv WALK.csv)");
      return;
    }
    for (auto& log : logs_) {
      if (log->problem.empty()) continue;
      log->reported = log->problem;
      report("error", log->problem);
      log->problem.clear();
    }
  }

  void broadcast_text(const std::string& text);
  void broadcast_binary(const std::shared_ptr<const std::string>& data);

  net::io_context& io_;
  const ViewOptions& options_;
  net::steady_timer timer_;
  std::vector<std::unique_ptr<Log>> logs_;
  std::vector<std::shared_ptr<WsSession>> sessions_;
  std::vector<std::string> messages_;
  bool had_error_ = false;
  double walk_offset_ = 0.01;
  std::string walk_offset_source_ = "default";
  double arrival_min_ = INFINITY;
  int reads_since_shift_ = 0;

  friend class WsSession;
  friend std::string hello_json(const Hub&);
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Hub& hub) : ws_(std::move(socket)), hub_(hub) {}

  void run(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.auto_fragment(false);  // a row message is one frame, written in one go
    ws_.write_buffer_bytes(1 << 16);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->hub_.join(self);
      self->read();
    });
  }

  void send(std::shared_ptr<const std::string> data, bool binary) {
    queue_.push_back({std::move(data), binary});
    if (queue_.size() == 1) write();
  }

 private:
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->hub_.leave(self.get());
        return;
      }
      self->buffer_.consume(self->buffer_.size());  // the page sends nothing that matters
      self->read();
    });
  }
  void write() {
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->queue_.clear();
        self->hub_.leave(self.get());
        return;
      }
      self->queue_.pop_front();
      if (!self->queue_.empty()) self->write();
    });
  }

  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<Out> queue_;
  Hub& hub_;
};

std::string hello_json(const Hub& h) {
  std::string out = "{\"type\":\"hello\",\"version\":1,\"mode\":" + json::quote(h.options_.live ? "live" : "replay");
  for (const auto& log : h.logs_)
    out += std::string(",\"") + log_key(log->kind) + "\":{\"path\":" + json::quote(log->follower.path()) +
           ",\"columns\":" + columns_json(log->kind) + "}";
  if (h.logs_.size() < 2) out += ",\"walk\":null";
  out += ",\"servos\":" + servos_json() + ",\"walk_offset\":" + json::number(h.walk_offset_) +
         ",\"walk_offset_source\":" + json::quote(h.walk_offset_source_) + ",\"urdf\":\"/model/darwin-op.urdf\"" +
         ",\"live_interval_ms\":" + std::to_string(h.options_.live_interval_ms) + "}";
  return out;
}

void Hub::join(const std::shared_ptr<WsSession>& s) {
  sessions_.push_back(s);
  auto text = [&](std::string m) { s->send(std::make_shared<const std::string>(std::move(m)), false); };
  text(hello_json(*this));
  for (const auto& log : logs_) {
    // In pieces of at most 4096 rows (3 MB), so a long log starts arriving at once.
    constexpr std::size_t kChunk = 4096;
    for (std::size_t first = 0; first < log->rows; first += kChunk) {
      const std::size_t n = std::min(kChunk, log->rows - first);
      s->send(row_message(log->kind, log->width(), log->values.data() + first * log->width(), n, first, wall_ms()), true);
    }
    if (!log->events.empty()) text(events_json(log->kind, log->events, 0));
    text(status_json(*log));
  }
  for (const auto& m : messages_) text(m);
  text("{\"type\":\"ready\"}");
}

void Hub::broadcast_text(const std::string& text) {
  auto data = std::make_shared<const std::string>(text);
  for (auto& s : std::vector<std::shared_ptr<WsSession>>(sessions_)) s->send(data, false);
}
void Hub::broadcast_binary(const std::shared_ptr<const std::string>& data) {
  for (auto& s : std::vector<std::shared_ptr<WsSession>>(sessions_)) s->send(data, true);
}

// Static files: the bundle (web_dir) and the URDF (assets_dir). A missing bundle gets a page that says
// why, in the same words as the terminal.
class Files {
 public:
  Files(const ViewOptions& o, Hub& hub) : options_(o), hub_(hub) {}

  bool check() {
    bool ok = true;
    if (!std::ifstream(options_.web_dir + "/index.html")) {
      bundle_problem_ = "no page to serve: " + options_.web_dir +
                        "/index.html is missing (the front end is built with node and npm; run ./.ci/install-deps, "
                        "then build the darwin-view-web target, or give --web DIR)";
      hub_.report("error", bundle_problem_);
      ok = false;
    }
    if (!std::ifstream(options_.assets_dir + "/darwin-op.urdf")) {
      hub_.report("error", options_.assets_dir + "/darwin-op.urdf: cannot read the robot model (give --assets DIR)");
      ok = false;
    }
    return ok;
  }

  http::response<http::string_body> handle(const http::request<http::string_body>& req) {
    std::string target(req.target());
    if (const auto q = target.find('?'); q != std::string::npos) target.resize(q);
    auto reply = [&](http::status status, std::string type, std::string body) {
      http::response<http::string_body> res{status, req.version()};
      res.set(http::field::server, "darwin-view");
      res.set(http::field::content_type, type);
      res.set(http::field::cache_control, "no-store");
      res.keep_alive(req.keep_alive());
      res.body() = std::move(body);
      res.prepare_payload();
      return res;
    };
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return reply(http::status::method_not_allowed, "text/plain", "GET only\n");
    if (target.find("..") != std::string::npos) return reply(http::status::bad_request, "text/plain", "bad path\n");
    std::string path;
    if (target == "/" || target == "/index.html") {
      if (!bundle_problem_.empty())
        return reply(http::status::ok, "text/html; charset=utf-8",
                     "<!doctype html><meta charset=utf-8><title>darwin-view</title><body style=\"font:16px sans-serif\">"
                     "<div id=\"messages\"><div class=\"error\" style=\"color:#fff;background:#b00020;padding:3px 8px\">"
                     "darwin-view: error: " +
                         html_escape(bundle_problem_) + "</div></div></body>\n");
      path = options_.web_dir + "/index.html";
    } else if (target == "/model/darwin-op.urdf") {
      path = options_.assets_dir + "/darwin-op.urdf";
    } else if (target.size() > 1 && target.find('/', 1) == std::string::npos) {
      path = options_.web_dir + target;  // app.js, app.css, ...
    } else {
      return reply(http::status::not_found, "text/plain", "not found: " + target + "\n");
    }
    std::string body;
    if (!read_file(path, body)) return reply(http::status::not_found, "text/plain", "not found: " + target + "\n");
    return reply(http::status::ok, content_type(path), std::move(body));
  }

 private:
  const ViewOptions& options_;
  Hub& hub_;
  std::string bundle_problem_;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Hub& hub, Files& files) : stream_(std::move(socket)), hub_(hub), files_(files) {}
  void run() { read(); }

 private:
  void read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      self->on_request();
    });
  }
  void on_request() {
    if (websocket::is_upgrade(request_)) {
      if (request_.target() == "/ws") std::make_shared<WsSession>(stream_.release_socket(), hub_)->run(std::move(request_));
      return;
    }
    auto res = std::make_shared<http::response<http::string_body>>(files_.handle(request_));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (res->need_eof()) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      self->read();
    });
  }
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  Hub& hub_;
  Files& files_;
};

class Listener {
 public:
  Listener(net::io_context& io, Hub& hub, Files& files) : io_(io), acceptor_(io), hub_(hub), files_(files) {}

  // One line on failure: the port in use, or the address not ours.
  bool listen(const std::string& host, unsigned short port, std::string& error) {
    boost::system::error_code ec;
    const auto address = net::ip::make_address(host, ec);
    if (ec) {
      error = "--host " + host + ": not an IP address (use 127.0.0.1, or 0.0.0.0 for every interface)";
      return false;
    }
    const tcp::endpoint endpoint(address, port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      const std::string where = host + ":" + std::to_string(port);
      if (ec == net::error::address_in_use)
        error = "port " + std::to_string(port) + " is in use (" + where + ": another darwin-view, or another server; see ss -ltnp 'sport = :" +
                std::to_string(port) + "'): pick another with --port N, or --port 0 for any free one";
      else if (ec == net::error::access_denied)
        error = where + ": permission denied (ports below 1024 need root): pick another with --port N";
      else
        error = where + ": cannot listen: " + ec.message();
      return false;
    }
    accept();
    return true;
  }
  unsigned short port() const { return acceptor_.local_endpoint().port(); }
  void close() {
    boost::system::error_code ec;
    acceptor_.close(ec);
  }

 private:
  void accept() {
    acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) std::make_shared<HttpSession>(std::move(socket), hub_, files_)->run();
      accept();
    });
  }
  net::io_context& io_;
  tcp::acceptor acceptor_;
  Hub& hub_;
  Files& files_;
};

}  // namespace

int run_view(const ViewOptions& options) {
  net::io_context io{1};
  Hub hub(io, options);
  Files files(options, hub);
  Listener listener(io, hub, files);
  std::string error;
  if (!listener.listen(options.host, options.port, error)) {
    say("error: " + error);
    return 3;
  }
  files.check();
  hub.start();
  const std::string host = options.host == "0.0.0.0" ? "127.0.0.1" : options.host;
  say("serving http://" + host + ":" + std::to_string(listener.port()) + "/ (" + (options.live ? "live" : "replay") +
      "; Ctrl-C to stop)");

  net::signal_set signals(io, SIGINT, SIGTERM);
  int signal_seen = 0;
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    signal_seen = sig;
    listener.close();
    hub.stop();
    io.stop();
  });
  try {
    io.run();
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what());
    return 1;
  }
  (void)signal_seen;
  return hub.had_error() ? 2 : 0;
}

}  // namespace darwin::view
