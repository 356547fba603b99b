#include "darwin/hil/bus_recording.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace darwin::hil {

namespace {

constexpr std::string_view kMagic = "darwin-bus-recording";
constexpr char kHex[] = "0123456789abcdef";

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32): catches a damaged record line.
std::uint32_t crc32(std::string_view text) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : text) c = table[(c ^ ch) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void append_hex32(std::string& out, std::uint32_t v) {
  for (int shift = 28; shift >= 0; shift -= 4) out += kHex[(v >> shift) & 0xF];
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;  // upper case is not what the writer produces: treat as damage
}

bool parse_int64(std::string_view s, std::int64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool has_line_break(std::string_view s) { return s.find_first_of("\r\n") != std::string_view::npos; }

std::string sys_error(int err) { return std::strerror(err); }

// Splits the next line off `text`; false when the text is used up. `terminated` says whether it
// ended with '\n' (a record without one was cut off).
bool next_line(std::string_view& text, std::string_view& line, bool& terminated) {
  if (text.empty()) return false;
  const auto nl = text.find('\n');
  terminated = nl != std::string_view::npos;
  line = text.substr(0, terminated ? nl : text.size());
  text.remove_prefix(terminated ? nl + 1 : text.size());
  return true;
}

// One record line: "<t_ns> <dir> <hex> <crc>". Returns an error text, empty when it parsed.
std::string parse_record(std::string_view line, Record& out) {
  const auto sp1 = line.find(' ');
  const auto sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  const auto sp3 = sp2 == std::string_view::npos ? sp2 : line.find(' ', sp2 + 1);
  if (sp3 == std::string_view::npos || line.find(' ', sp3 + 1) != std::string_view::npos)
    return "not a record (expected: TIME_NS DIRECTION HEX CRC32)";
  const std::string_view t = line.substr(0, sp1), dir = line.substr(sp1 + 1, sp2 - sp1 - 1),
                         hex = line.substr(sp2 + 1, sp3 - sp2 - 1), crc = line.substr(sp3 + 1);
  if (!parse_int64(t, out.t_ns)) return "bad time '" + std::string(t) + "'";
  if (dir == ">") out.direction = Direction::HostToRobot;
  else if (dir == "<") out.direction = Direction::RobotToHost;
  else return "bad direction '" + std::string(dir) + "' (expected > or <)";
  if (crc.size() != 8) return "bad CRC field";
  std::uint32_t want = 0;
  for (char c : crc) {
    const int v = hex_value(c);
    if (v < 0) return "bad CRC field";
    want = (want << 4) | static_cast<std::uint32_t>(v);
  }
  if (crc32(line.substr(0, sp3)) != want) return "CRC mismatch: the record is damaged";
  if (hex.empty() || hex.size() % 2) return "bad byte field (odd or empty hex)";
  out.bytes.resize(hex.size() / 2);
  for (std::size_t i = 0; i < out.bytes.size(); ++i) {
    const int hi = hex_value(hex[2 * i]), lo = hex_value(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return "bad byte field (not lower-case hex)";
    out.bytes[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  return {};
}

}  // namespace

char direction_symbol(Direction d) { return d == Direction::HostToRobot ? '>' : '<'; }
const char* direction_label(Direction d) { return d == Direction::HostToRobot ? "host>" : "robot<"; }

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string utc_now_text() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  tm utc{};
  ::gmtime_r(&ts.tv_sec, &utc);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%09ldZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, ts.tv_nsec);
  return buf;
}

RecordingReadResult parse_recording(std::string_view text, const std::string& name) {
  RecordingReadResult result;
  Recording& rec = result.recording;
  std::size_t line_no = 0;
  std::string_view line;
  bool terminated = false;
  auto fail = [&](const std::string& what) {
    result.error = name + ":" + std::to_string(line_no) + ": " + what;
    return std::move(result);  // the caller returns at once
  };

  if (!next_line(text, line, terminated)) {
    line_no = 1;
    return fail("empty file, not a bus recording");
  }
  ++line_no;
  if (line.substr(0, kMagic.size()) != kMagic || line.size() < kMagic.size() + 2 || line[kMagic.size()] != ' ')
    return fail("not a bus recording (first line should be '" + std::string(kMagic) + " " +
                std::to_string(kRecordingVersion) + "')");
  if (line.substr(kMagic.size() + 1) != std::to_string(kRecordingVersion))
    return fail("recording format version '" + std::string(line.substr(kMagic.size() + 1)) +
                "' is not one this dxl reads (version " + std::to_string(kRecordingVersion) + ")");

  bool have_start = false, have_mono = false, have_host = false, have_robot = false, have_baud = false;
  for (;;) {
    if (!next_line(text, line, terminated)) return fail("the header ends before its 'records' line (truncated)");
    ++line_no;
    if (!terminated) return fail("the header is cut off (truncated)");
    if (line == "records") break;
    const auto sp = line.find(' ');
    const std::string_view key = line.substr(0, sp), value = sp == std::string_view::npos ? "" : line.substr(sp + 1);
    if (key == "start_utc") {
      rec.header.start_utc = value;
      have_start = true;
    } else if (key == "start_monotonic_ns") {
      if (!parse_int64(value, rec.header.start_monotonic_ns)) return fail("bad start_monotonic_ns '" + std::string(value) + "'");
      have_mono = true;
    } else if (key == "host") {
      rec.header.host = value;
      have_host = true;
    } else if (key == "robot") {
      rec.header.robot = value;
      have_robot = true;
    } else if (key == "baud") {
      std::int64_t b = 0;
      if (!parse_int64(value, b) || b <= 0 || b > 100'000'000) return fail("bad baud '" + std::string(value) + "'");
      rec.header.baud = static_cast<std::uint32_t>(b);
      have_baud = true;
    }  // other keys: ignored, so that a later writer may add information without a new version
  }
  const char* missing = !have_start ? "start_utc" : !have_mono ? "start_monotonic_ns" : !have_host ? "host"
                        : !have_robot ? "robot" : !have_baud ? "baud" : nullptr;
  if (missing) return fail(std::string("the header has no ") + missing + " line");
  result.header_ok = true;

  std::int64_t last_t = 0;
  while (next_line(text, line, terminated)) {
    ++line_no;
    if (rec.end) return fail("text after the 'end' line");
    if (!terminated) return fail("the last record is cut off (truncated file)");
    if (line.substr(0, 4) == "end ") {
      RecordingEnd end;
      const std::string_view rest = line.substr(4);
      const auto sp = rest.find(' ');
      if (!parse_int64(rest.substr(0, sp), end.t_ns)) return fail("bad time in the 'end' line");
      end.reason = sp == std::string_view::npos ? "" : rest.substr(sp + 1);
      rec.end = std::move(end);
      continue;
    }
    Record r;
    const std::string why = parse_record(line, r);
    if (!why.empty()) return fail(why);
    if (r.t_ns < last_t) return fail("time goes backwards (" + std::to_string(r.t_ns) + " after " + std::to_string(last_t) + ")");
    last_t = r.t_ns;
    rec.records.push_back(std::move(r));
  }
  return result;
}

RecordingReadResult read_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    RecordingReadResult r;
    r.error = path + ": cannot open: " + sys_error(errno);
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    RecordingReadResult r;
    r.error = path + ": read failed: " + sys_error(errno);
    return r;
  }
  return parse_recording(text.str(), path);
}

// ---- RecordingWriter ------------------------------------------------------------------------------

RecordingWriter::RecordingWriter(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}

RecordingWriter::~RecordingWriter() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<RecordingWriter> RecordingWriter::create(const std::string& path, const RecordingHeader& h,
                                                         std::string& error) {
  for (const std::string* field : {&h.start_utc, &h.host, &h.robot})
    if (has_line_break(*field)) {
      error = path + ": cannot record a port name that contains a line break";
      return nullptr;
    }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    error = path + (err == EEXIST ? ": already exists; choose another name (a recording is never overwritten)"
                                  : ": cannot create: " + sys_error(err));
    return nullptr;
  }
  std::unique_ptr<RecordingWriter> w(new RecordingWriter(fd, path));
  w->line_ = std::string(kMagic) + " " + std::to_string(kRecordingVersion) + "\nstart_utc " + h.start_utc +
             "\nstart_monotonic_ns " + std::to_string(h.start_monotonic_ns) + "\nhost " + h.host + "\nrobot " +
             h.robot + "\nbaud " + std::to_string(h.baud) + "\nrecords\n";
  if (!w->write_line(error)) {
    ::close(w->fd_);
    w->fd_ = -1;
    ::unlink(path.c_str());  // nothing of value in it: no half-written file left behind
    return nullptr;
  }
  return w;
}

bool RecordingWriter::write_line(std::string& error) {
  if (failed_ || fd_ < 0) {
    error = path_ + ": the recording already failed or was finished";
    return false;
  }
  std::size_t done = 0;
  while (done < line_.size()) {
    const ssize_t n = ::write(fd_, line_.data() + done, line_.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const int err = n < 0 ? errno : EIO;
    failed_ = true;
    // Cut a partly written line off again, so the file stays valid up to its last complete record.
    const bool cut = done == 0 || ::ftruncate(fd_, good_size_) == 0;
    error = path_ + ": write failed: " + sys_error(err) + "; the recording ends at its last complete record (" +
            std::to_string(records_) + " records" + (cut ? ")" : ", but the partial line could not be cut off)");
    return false;
  }
  good_size_ += static_cast<long long>(line_.size());
  return true;
}

bool RecordingWriter::append(std::int64_t t_ns, Direction direction, std::span<const std::uint8_t> bytes,
                             std::string& error) {
  if (bytes.empty()) return true;
  line_.clear();
  char digits[24];
  const auto end = std::to_chars(digits, digits + sizeof digits, t_ns).ptr;
  line_.append(digits, end);
  line_ += ' ';
  line_ += direction_symbol(direction);
  line_ += ' ';
  for (const std::uint8_t b : bytes) {
    line_ += kHex[b >> 4];
    line_ += kHex[b & 0xF];
  }
  const std::uint32_t crc = crc32(line_);
  line_ += ' ';
  append_hex32(line_, crc);
  line_ += '\n';
  if (!write_line(error)) return false;
  ++records_;
  return true;
}

bool RecordingWriter::finish(std::int64_t t_ns, std::string_view reason, std::string& error) {
  std::string clean(reason);
  for (char& c : clean)
    if (c == '\n' || c == '\r') c = ' ';
  line_ = "end " + std::to_string(t_ns) + " " + clean + "\n";
  const bool ok = write_line(error);
  if (fd_ >= 0) {
    if (ok && ::fsync(fd_) != 0 && errno != EINVAL) {
      error = path_ + ": fsync failed: " + sys_error(errno);
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    ::close(fd_);
    fd_ = -1;
  }
  return ok;
}

}  // namespace darwin::hil
