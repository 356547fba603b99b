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
      poll(*log);
      log->read_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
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
    std::size_t width() const { return schema(kind).columns.size(); }
  };

  static std::string fixed(double v, int decimals = 2) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
  }

  void arm_timer() {
    timer_.expires_after(std::chrono::milliseconds(options_.live_interval_ms));
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      std::size_t truth_before = logs_[0]->rows, walk_before = logs_.size() > 1 ? logs_[1]->rows : 0;
      for (auto& log : logs_) {
        poll(*log);
        update_state(*log);
      }
      if (logs_.size() > 1) estimate_walk_offset(truth_before, walk_before);
      arm_timer();
    });
  }

  // Live, without --walk-offset: darwin-walk's t_run counts from its first bus period, darwin-sim's t from
  // its own start (realtime) or its first BULK_READ (lockstep). Both files grow as the run goes, so the
  // newest rows of the two, read in the same poll, are (nearly) simultaneous: truth t - t_run of them,
  // the median of the first such polls, rounded to the period, is the offset.
  void estimate_walk_offset(std::size_t truth_before, std::size_t walk_before) {
    if (walk_offset_source_ == "option" || offset_samples_.size() >= 25) return;
    const Log &truth = *logs_[0], &walk = *logs_[1];
    if (truth.rows <= truth_before || walk.rows <= walk_before || walk.rows < 2) return;
    const std::size_t t_run = 1;  // walk schema: t, t_run, ...
    const double walk_t = walk.values[(walk.rows - 1) * walk.width() + t_run];
    const double truth_t = truth.values[(truth.rows - 1) * truth.width()];
    if (!std::isfinite(walk_t) || !std::isfinite(truth_t)) return;
    offset_samples_.push_back(truth_t - walk_t);
    std::vector<double> s = offset_samples_;
    std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
    const double period = 0.01;
    const double offset = std::round(s[s.size() / 2] / period) * period + kLiveOffsetBias;
    if (std::abs(offset - walk_offset_) > 1e-9 || walk_offset_source_ != "estimated") {
      walk_offset_ = offset;
      walk_offset_source_ = "estimated";
      broadcast_text(offset_json());
    }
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

  void poll(Log& log) {
    LogFollower::PollResult r = log.follower.poll();
    const double read_ms = wall_ms();
    if (r.restarted) {
      log.values.clear();
      log.rows = 0;
      log.events.clear();
      log.reported.clear();
      if (log.kind == LogKind::Truth || walk_offset_source_ == "estimated") offset_samples_.clear();
      say(log.follower.path() + ": the file was replaced or cut back (a new run?): starting over");
      broadcast_text(std::string("{\"type\":\"reset\",\"log\":\"") + log_key(log.kind) + "\"}");
    }
    if (r.rows.rows) {
      const std::size_t first = log.rows;
      log.values.insert(log.values.end(), r.rows.values.begin(), r.rows.values.end());
      log.rows += r.rows.rows;
      broadcast_binary(row_message(log.kind, log.width(), r.rows.values.data(), r.rows.rows, first, read_ms));
      if (!r.rows.events.empty()) {
        const std::size_t from = log.events.size();
        log.events.insert(log.events.end(), r.rows.events.begin(), r.rows.events.end());
        broadcast_text(events_json(log.kind, log.events, from));
      }
    }
    if (!r.problem.empty() && r.problem != log.reported) {
      log.reported = r.problem;
      report("error", r.problem);
    }
  }

  void broadcast_text(const std::string& text);
  void broadcast_binary(const std::shared_ptr<const std::string>& data);

  // Lockstep pairing (hil/experiment): the ground-truth row that answers darwin-walk's period at t_run is
  // the one at t_run + one period. darwin-walk writes a period's row during the next period's exchange, so
  // the newest rows of a poll are one period further apart than that: take it off.
  static constexpr double kLiveOffsetBias = -0.01;

  net::io_context& io_;
  const ViewOptions& options_;
  net::steady_timer timer_;
  std::vector<std::unique_ptr<Log>> logs_;
  std::vector<std::shared_ptr<WsSession>> sessions_;
  std::vector<std::string> messages_;
  bool had_error_ = false;
  double walk_offset_ = 0.01;
  std::string walk_offset_source_ = "default";
  std::vector<double> offset_samples_;

  friend class WsSession;
  friend std::string hello_json(const Hub&);
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Hub& hub) : ws_(std::move(socket)), hub_(hub) {}

  void run(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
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
  if (walk_offset_source_ == "estimated") text(offset_json());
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
                     "<p id=\"messages\" class=\"error\" style=\"color:#b00\">darwin-view: error: " +
                         html_escape(bundle_problem_) + "</p></body>\n");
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
