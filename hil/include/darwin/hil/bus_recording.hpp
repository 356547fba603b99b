#pragma once
// Bus recordings: what `dxl tap` writes and `dxl decode` / `dxl replay` read. A line-based text file,
// format version 1 (hil/README.md, "Bus recordings"):
//
//   darwin-bus-recording 1
//   start_utc 2025-01-31T12:00:00.123456789Z
//   start_monotonic_ns 81234567890123
//   host pty /tmp/tap -> /dev/pts/7
//   robot /dev/ttyUSB0
//   baud 1000000
//   records
//   317932059 > ffffc80403180117 770b0edf    t_ns since start, direction (> host to robot), the chunk
//   318448921 < ffffc8020035 5f6db925        in hex, CRC-32 of everything before it on the line
//   end 1967052532 host hung up
//
// Every record is one chunk as read from one side, in the order read. Each line is written with one
// write(2) as soon as its chunk has been forwarded, so a killed tap leaves every complete record; the
// `end` line is only written by a tap that stopped normally. Nothing here throws.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace darwin::hil {

enum class Direction : std::uint8_t { HostToRobot, RobotToHost };
// '>' host to robot, '<' robot to host (the record's direction field).
char direction_symbol(Direction d);
// "host>" / "robot<" for listings.
const char* direction_label(Direction d);

inline constexpr int kRecordingVersion = 1;

struct RecordingHeader {
  std::string start_utc;              // wall-clock start, informational
  std::int64_t start_monotonic_ns = 0;  // CLOCK_MONOTONIC at the start; record times count from here
  std::string host;                   // what the host side was: "pty LINK -> /dev/pts/N" or a port
  std::string robot;                  // the robot-side port
  std::uint32_t baud = 0;             // line rate of the serial ports (nominal on a pty)
};

struct Record {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC when the chunk was read, minus start_monotonic_ns
  Direction direction = Direction::HostToRobot;
  std::vector<std::uint8_t> bytes;  // never empty
};

struct RecordingEnd {
  std::int64_t t_ns = 0;
  std::string reason;  // "host hung up", "interrupted (SIGINT)", ...
};

struct Recording {
  RecordingHeader header;
  std::vector<Record> records;
  std::optional<RecordingEnd> end;  // absent: the tap was stopped before it could write it (killed)
};

struct RecordingReadResult {
  Recording recording;  // everything read before `error` (all of it when error is empty)
  bool header_ok = false;
  std::string error;    // "FILE:LINE: what is wrong"; empty when the whole file is valid
  bool ok() const { return error.empty(); }
};

RecordingReadResult read_recording(const std::string& path);
// The same from text in memory; `name` stands for the file in messages.
RecordingReadResult parse_recording(std::string_view text, const std::string& name);

// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns();
// "2025-01-31T12:00:00.123456789Z" for now.
std::string utc_now_text();

class RecordingWriter {
 public:
  // Creates `path` (never replaces an existing file) and writes the header. Null with `error` set.
  static std::unique_ptr<RecordingWriter> create(const std::string& path, const RecordingHeader& header,
                                                 std::string& error);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Appends one record with a single write(2). On failure the file is cut back to the last complete
  // record and every later call fails too.
  bool append(std::int64_t t_ns, Direction direction, std::span<const std::uint8_t> bytes, std::string& error);
  // Writes the `end` line and closes the file.
  bool finish(std::int64_t t_ns, std::string_view reason, std::string& error);

  const std::string& path() const { return path_; }
  std::uint64_t records() const { return records_; }

 private:
  RecordingWriter(int fd, std::string path);
  bool write_line(std::string& error);

  int fd_ = -1;
  std::string path_;
  std::string line_;  // reused: no allocation per record once warm
  std::uint64_t records_ = 0;
  long long good_size_ = 0;  // bytes up to the last complete line
  bool failed_ = false;
};

}  // namespace darwin::hil
