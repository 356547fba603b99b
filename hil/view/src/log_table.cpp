#include "darwin/view/log_table.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unordered_map>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "darwin/view/servo_map.hpp"

namespace darwin::view {

namespace {

LogSchema make_truth_schema() {
  LogSchema s;
  auto add = [&](std::string name, bool required) {
    s.columns.push_back(std::move(name));
    s.required.push_back(required);
  };
  add("t", true);
  for (const char* c : {"base_x", "base_y", "base_z", "roll", "pitch", "yaw"}) add(c, true);
  for (const char* c : {"com_x", "com_y", "com_z", "cop_x", "cop_y", "force_l", "force_r", "push_fx", "push_fy", "push_fz",
                        "cop_lx", "cop_ly", "cop_rx", "cop_ry", "fallen"})
    add(c, false);
  for (const char* foot : {"l", "r"})
    for (const char* c : {"x", "y", "z", "yaw", "roll", "pitch"}) add(std::string("sole_") + foot + c, false);
  for (const auto& s_ : kServoJoints) add("q_" + std::string(s_.servo), true);
  return s;
}

LogSchema make_walk_schema() {
  LogSchema s;
  auto add = [&](std::string name, bool required) {
    s.columns.push_back(std::move(name));
    s.required.push_back(required);
  };
  add("t", true);
  add("t_run", false);
  add("zmp_ref_x", true);
  add("zmp_ref_y", true);
  for (const char* c : {"com_ref_x", "com_ref_y", "zmp_meas_x", "zmp_meas_y", "phase"}) add(c, false);
  for (const char* foot : {"l", "r"})
    for (const char* c : {"x", "y", "z", "yaw"}) add(std::string("foot_") + foot + "_" + c, true);
  for (const char* c : {"com_est_x", "com_est_y", "panel_state"}) add(c, false);
  // Not in the file: the ground-truth time of the row, set by darwin-view (view_server.cpp).
  add("t_truth", false);
  for (int id = 1; id <= 20; ++id) add("q_cmd_" + std::to_string(id), false);
  return s;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

template <class F>
void split(std::string_view line, char sep, F&& f) {
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(sep, start);
    if (end == std::string_view::npos) {
      f(line.substr(start));
      return;
    }
    f(line.substr(start, end - start));
    start = end + 1;
  }
}

bool to_double(std::string_view cell, double& v) {
  cell = trim(cell);
  if (cell.empty()) {
    v = std::nan("");
    return true;
  }
  const char* first = cell.data();
  if (*first == '+') ++first;
  const auto r = std::from_chars(first, cell.data() + cell.size(), v);
  return r.ec == std::errc() && r.ptr == cell.data() + cell.size();
}

std::string join(const std::vector<std::string>& names, std::size_t max = 6) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

std::string format_seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}

}  // namespace

const LogSchema& truth_schema() {
  static const LogSchema s = make_truth_schema();
  return s;
}
const LogSchema& walk_schema() {
  static const LogSchema s = make_walk_schema();
  return s;
}
const LogSchema& schema(LogKind kind) { return kind == LogKind::Truth ? truth_schema() : walk_schema(); }
const char* kind_name(LogKind kind) { return kind == LogKind::Truth ? "ground-truth log" : "darwin-walk log"; }

bool map_header(std::string_view header, LogKind kind, HeaderMap& map, std::string& error) {
  std::vector<std::string> names;
  split(header, ',', [&](std::string_view c) { names.emplace_back(trim(c)); });
  std::unordered_map<std::string, int> index;
  for (std::size_t i = 0; i < names.size(); ++i) index.emplace(names[i], static_cast<int>(i));
  auto has = [&](const char* n) { return index.count(n) != 0; };

  double number;
  if (!names.empty() && !names[0].empty() && to_double(names[0], number)) {
    error = "the first line is data, not a header of column names (is this a CSV log from darwin-sim or darwin-walk?)";
    return false;
  }
  const LogSchema& s = schema(kind);
  map = HeaderMap{};
  map.file_columns = names.size();
  map.source.assign(s.columns.size(), -1);
  std::vector<std::string> missing, missing_joints;
  for (std::size_t c = 0; c < s.columns.size(); ++c) {
    const auto it = index.find(s.columns[c]);
    if (it != index.end()) {
      map.source[c] = it->second;
    } else if (s.required[c]) {
      (s.columns[c].rfind("q_", 0) == 0 ? missing_joints : missing).push_back(s.columns[c]);
    }
  }
  if (kind == LogKind::Truth) {
    if (const auto it = index.find("event"); it != index.end()) map.event_column = it->second;
    if (!has("base_x") && has("zmp_ref_x") && has("t_run")) {
      map.other_kind = true;
      error = "this is a darwin-walk log, not darwin-sim's ground truth (the ground truth comes first: darwin-view TRUTH.csv [WALK.csv])";
      return false;
    }
    if (missing_joints.size() == kServoJoints.size()) {
      error = "no joint angle columns (q_R_SHOULDER_PITCH ... q_HEAD_TILT): the robot's pose cannot be drawn; "
              "darwin-view needs darwin-sim's --log ground truth (ODE plant)";
      return false;
    }
    if (!missing_joints.empty()) {
      error = "joint angle columns missing: " + join(missing_joints) + " (the robot's pose cannot be drawn)";
      return false;
    }
  } else if (has("base_x") && has("q_R_KNEE") && !has("zmp_ref_x")) {
    map.other_kind = true;
    error = "this is darwin-sim's ground truth, not a darwin-walk log (darwin-view TRUTH.csv [WALK.csv])";
    return false;
  }
  if (!missing.empty()) {
    error = "columns missing: " + join(missing) + " (not a " + std::string(kind_name(kind)) + "?)";
    return false;
  }
  return true;
}

bool parse_row(std::string_view line, const HeaderMap& map, std::vector<double>& out, std::vector<LogEvent>& events,
               std::string& error) {
  // Cells by position; rows of these logs have ~100 cells, so a small reused vector.
  thread_local std::vector<std::string_view> cells;
  cells.clear();
  split(line, ',', [&](std::string_view c) { cells.push_back(c); });
  if (cells.size() != map.file_columns) {
    error = (cells.size() < map.file_columns ? "only " : "") + std::to_string(cells.size()) + " cells, the header has " +
            std::to_string(map.file_columns);
    return false;
  }
  const std::size_t before = out.size();
  for (std::size_t c = 0; c < map.source.size(); ++c) {
    double v = std::nan("");
    if (map.source[c] >= 0 && !to_double(cells[static_cast<std::size_t>(map.source[c])], v)) {
      out.resize(before);
      error = "cell " + std::to_string(map.source[c] + 1) + ": '" + std::string(trim(cells[static_cast<std::size_t>(map.source[c])])) +
              "' is not a number";
      return false;
    }
    out.push_back(v);
  }
  if (map.event_column >= 0) {
    const std::string_view cell = trim(cells[static_cast<std::size_t>(map.event_column)]);
    if (!cell.empty()) {
      const double t = out[before];
      split(cell, ';', [&](std::string_view k) {
        k = trim(k);
        if (!k.empty()) events.push_back({t, std::string(k)});
      });
    }
  }
  return true;
}

LogFollower::LogFollower(std::string path, LogKind kind) : path_(std::move(path)), kind_(kind) {}

void LogFollower::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = State::Missing;
  offset_ = 0;
  pending_.clear();
  line_ = 0;
  rows_ = 0;
  last_t_ = 0;
  failure_.clear();
}

bool LogFollower::open_if_needed(PollResult& r) {
  if (fd_ >= 0) {
    // Replaced (another inode at the path) or cut back (a new run truncating it): start over.
    struct stat now {};
    struct stat open_file {};
    const bool replaced = ::stat(path_.c_str(), &now) == 0 && (now.st_ino != inode_ || now.st_dev != device_);
    const bool shrunk = ::fstat(fd_, &open_file) == 0 && static_cast<std::uint64_t>(open_file.st_size) < offset_ + pending_.size();
    if (!replaced && !shrunk) return true;
    reset();
    r.restarted = true;
  }
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    missing_reason_ = std::strerror(errno);
    if (errno != ENOENT && state_ != State::Failed) {
      state_ = State::Failed;
      failure_ = path_ + ": cannot open: " + missing_reason_;
      r.problem = failure_;
    }
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    if (state_ != State::Failed) {
      state_ = State::Failed;
      failure_ = path_ + ": not a regular file";
      r.problem = failure_;
    }
    return false;
  }
  fd_ = fd;
  inode_ = st.st_ino;
  device_ = st.st_dev;
  state_ = State::NoHeader;
  return true;
}

LogFollower::PollResult LogFollower::poll() {
  PollResult r;
  if (!open_if_needed(r)) return r;
  if (state_ == State::Failed) return r;  // a bad header or row: wait for the file to be replaced

  const std::size_t width = schema(kind_).columns.size();
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::pread(fd_, buf, sizeof buf, static_cast<off_t>(offset_ + pending_.size()));
    if (n < 0) {
      if (errno == EINTR) continue;
      state_ = State::Failed;
      failure_ = path_ + ": read failed: " + std::strerror(errno);
      r.problem = failure_;
      return r;
    }
    if (n == 0) break;
    pending_.append(buf, static_cast<std::size_t>(n));
    // Consume every complete line now, so pending_ stays small while a large file is read.
    std::size_t start = 0;
    for (std::size_t nl; (nl = pending_.find('\n', start)) != std::string::npos; start = nl + 1) {
      std::string_view line(pending_.data() + start, nl - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      ++line_;
      std::string error;
      if (state_ == State::NoHeader) {
        if (!map_header(line, kind_, map_, error)) {
          state_ = State::Failed;
          failure_ = path_ + ":1: " + error;
          r.problem = failure_;
          offset_ += nl + 1;
          pending_.erase(0, nl + 1);
          return r;
        }
        state_ = State::Rows;
        r.header_now = true;
        continue;
      }
      if (line.empty()) continue;
      if (!parse_row(line, map_, r.rows.values, r.rows.events, error)) {
        state_ = State::Failed;
        failure_ = path_ + ":" + std::to_string(line_) + ": " + error + "; showing the " + std::to_string(rows_) +
                   " rows before it" + (rows_ ? " (to t = " + format_seconds(last_t_) + " s)" : "");
        r.problem = failure_;
        offset_ += nl + 1;
        pending_.erase(0, nl + 1);
        return r;
      }
      ++r.rows.rows;
      ++rows_;
      last_t_ = r.rows.values[r.rows.values.size() - width];
    }
    offset_ += start;
    pending_.erase(0, start);
  }
  return r;
}

std::string LogFollower::finish() const {
  switch (state_) {
    case State::Missing:
      return path_ + ": cannot open: " + (missing_reason_.empty() ? std::string("No such file or directory") : missing_reason_);
    case State::Failed:
      return failure_;
    case State::NoHeader:
      return pending_.empty() ? path_ + ": empty file, no header line (was the run started?)"
                              : path_ + ":1: the header line is cut off (no newline): the log is truncated";
    case State::Rows:
      break;
  }
  if (!pending_.empty()) {
    std::size_t cells = 1;
    for (char c : pending_) cells += c == ',';
    return path_ + ":" + std::to_string(line_ + 1) + ": the last row is cut off (" + std::to_string(cells) + " of " +
           std::to_string(map_.file_columns) + " cells, no newline): the log is truncated; showing the " +
           std::to_string(rows_) + " complete rows" + (rows_ ? " (to t = " + format_seconds(last_t_) + " s)" : "");
  }
  if (rows_ == 0) return path_ + ": no rows after the header (the run wrote nothing yet?)";
  return "";
}

}  // namespace darwin::view
