#pragma once
// The two CSV logs darwin-view shows, read as they are written: darwin-sim's ground truth (`--log`,
// sim/README.md) and darwin-walk's log (`--log`, controller/app/README.md). A LogFollower reads what has
// been appended to its file since the last call, so the same code loads a finished log (replay) and
// tails one that is still being written (live). Only the columns the page uses are kept, as doubles,
// in the order of `LogSchema::columns` (a column the file lacks reads NaN, if it is optional).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <sys/types.h>

namespace darwin::view {

enum class LogKind { Truth, Walk };

struct LogSchema {
  std::vector<std::string> columns;  // what is kept, in order
  std::vector<bool> required;        // per column: a file without it is refused
};
// Ground truth: t, the trunk pose, COM, CoP, foot forces, push, per-foot CoP, fallen, the sole frames,
// the 20 servo angles q_<NAME> (servo_map.hpp) and the event column (kept as text, not a column here).
// Required: t, base_x/y/z, roll, pitch, yaw and every q_*.
const LogSchema& truth_schema();
// darwin-walk: t, t_run, zmp_ref_x/y, com_ref_x/y, zmp_meas_x/y, phase, foot_l_*/foot_r_* (x, y, z, yaw),
// com_est_x/y, panel_state, t_truth (never in the file: darwin-view puts the row's ground-truth time there),
// the commanded servo angles q_cmd_1..20. Required: t, zmp_ref_x/y and the foot_* columns.
const LogSchema& walk_schema();
const LogSchema& schema(LogKind kind);
const char* kind_name(LogKind kind);  // "ground-truth log", "darwin-walk log"

struct LogEvent {
  double t;
  std::string kind;  // one of the event column's ';'-separated names (power_on, push_start, fall, ...)
};

// Rows read by one poll: row-major, schema(kind).columns.size() values per row.
struct LogRows {
  std::vector<double> values;
  std::size_t rows = 0;
  std::vector<LogEvent> events;
};

// The header line checked against the schema: which file column feeds each kept column (-1 = absent).
// `error` names what is wrong in one line (a controller log given as the ground truth and the other way
// round are recognised and said so).
struct HeaderMap {
  std::vector<int> source;  // per kept column: index in the file's header, or -1
  int event_column = -1;    // ground truth's `event`
  std::size_t file_columns = 0;
  bool other_kind = false;  // set with the error when the header is the other log's
};
bool map_header(std::string_view header, LogKind kind, HeaderMap& map, std::string& error);

// One complete data line (no '\n') into `out` (appended) and its events. On a malformed row returns
// false with `error` saying what (cells missing, a cell that is not a number); `out` is left as it was.
bool parse_row(std::string_view line, const HeaderMap& map, std::vector<double>& out, std::vector<LogEvent>& events,
               std::string& error);

// Follows one file. poll() reads what was appended; a file that does not exist yet, or has no complete
// header line yet, is waited for; a file that shrank or was replaced (a new run writing the same path)
// starts over (PollResult::restarted).
class LogFollower {
 public:
  enum class State { Missing, NoHeader, Rows, Failed };
  struct PollResult {
    bool restarted = false;     // the rows read before are gone: the file was replaced or truncated
    bool header_now = false;    // the header became known in this poll
    LogRows rows;               // new complete rows
    std::string problem;        // a new one-line problem (bad header, bad row); empty if none
  };

  LogFollower(std::string path, LogKind kind);
  PollResult poll();
  // After the last poll of a finished log (replay): a last line without its '\n' is a cut-off row. Returns
  // the one-line message for it, or "" if the file ended cleanly. A file never found or without a header
  // gives its message here too.
  std::string finish() const;

  State state() const { return state_; }
  const std::string& path() const { return path_; }
  LogKind kind() const { return kind_; }
  std::size_t rows() const { return rows_; }        // complete rows kept since the (last) start
  double last_t() const { return last_t_; }
  const std::string& failure() const { return failure_; }  // the problem that stopped it (State::Failed)
  bool other_kind() const { return state_ == State::Failed && map_.other_kind; }  // the other log's header

 private:
  void reset();
  bool open_if_needed(PollResult& r);
  std::string path_;
  LogKind kind_;
  State state_ = State::Missing;
  int fd_ = -1;
  ino_t inode_ = 0;
  dev_t device_ = 0;
  std::uint64_t offset_ = 0;  // bytes consumed up to the end of the last complete line
  std::string pending_;       // bytes after the last '\n'
  std::size_t line_ = 0;      // lines consumed (1 = the header)
  std::size_t rows_ = 0;
  double last_t_ = 0;
  HeaderMap map_;
  std::string failure_;
  std::string missing_reason_;
};

}  // namespace darwin::view
