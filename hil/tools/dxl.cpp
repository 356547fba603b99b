// dxl: scriptable Dynamixel 1.0 bench tool (in the spirit of ROBOTIS dxl_monitor).
//
//   dxl --port PATH [--baud N] [--json] [--timeout-ms X] [--retries N] COMMAND ...
//
// tap / decode / replay (bus recordings) live in recording_commands.cpp, imu-calibrate in
// imu_calibrate_command.cpp (its measurement in imu_calibration.cpp).
//
// Exit codes: 0 success, 1 bus/device failure (timeout, corrupt reply, status error on a write),
// 2 bad arguments, 3 the port could not be opened or vanished, 4 imu-calibrate could not use what it
// measured, 130 interrupted (Ctrl-C / SIGTERM).
// On failure exactly one line goes to stderr: "dxl: error: ...".
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"
#include "dxl_tool.hpp"

namespace proto = darwin::protocols;
using darwin::hil::BusMaster;
using darwin::hil::BusMasterConfig;
using darwin::hil::SerialLink;
using darwin::hil::SerialOptions;
using darwin::hil::TxResult;
using darwin::hil::TxStatus;
using namespace dxl_tool;

namespace {

extern "C" void on_signal(int sig) { g_stop = sig; }

void install_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: sleeps and polls return EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string one_line(std::string s) {
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

[[noreturn]] void usage(const std::string& msg) { throw Failure{kUsage, msg}; }

// Decimal, or hex with 0x. Whole string must parse.
unsigned long parse_number(const std::string& text, unsigned long max, const std::string& what) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string digits = hex ? text.substr(2) : text;
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [&](unsigned char c) {
        return hex ? std::isxdigit(c) : std::isdigit(c);
      }))
    usage("bad " + what + " '" + text + "': expected a number 0.." + std::to_string(max));
  errno = 0;
  const unsigned long v = std::strtoul(digits.c_str(), nullptr, hex ? 16 : 10);
  if (errno == ERANGE || v > max)
    usage("bad " + what + " '" + text + "': out of range 0.." + std::to_string(max));
  return v;
}

std::uint8_t parse_id(const std::string& text, bool allow_broadcast = false) {
  return static_cast<std::uint8_t>(
      parse_number(text, allow_broadcast ? proto::kBroadcastId : proto::kMaxDeviceId,
                   allow_broadcast ? "ID (0..253, 254 = broadcast)" : "ID"));
}

bool parse_on_off(const std::string& text) {
  if (text == "on" || text == "1") return true;
  if (text == "off" || text == "0") return false;
  usage("expected on or off, got '" + text + "'");
}

// ---- tiny JSON writer ---------------------------------------------------------------------------
std::string json_escape(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

class Json {
 public:
  Json& key(std::string_view k) {
    sep();
    s_ += json_escape(k) + ":";
    fresh_ = true;
    return *this;
  }
  Json& str(std::string_view v) { return raw(json_escape(v)); }
  Json& num(long long v) { return raw(std::to_string(v)); }
  Json& num_d(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return raw(buf);
  }
  Json& boolean(bool v) { return raw(v ? "true" : "false"); }
  Json& open_obj() { return raw_open("{"); }
  Json& close_obj() { return raw_close("}"); }
  Json& open_arr() { return raw_open("["); }
  Json& close_arr() { return raw_close("]"); }
  Json& bytes(std::span<const std::uint8_t> b) {
    open_arr();
    for (auto x : b) num(x);
    return close_arr();
  }
  const std::string& text() const { return s_; }

 private:
  void sep() {
    if (!fresh_) s_ += ",";
    fresh_ = false;
  }
  Json& raw(std::string_view v) {
    sep();
    s_ += v;
    return *this;
  }
  Json& raw_open(const char* c) {
    sep();
    s_ += c;
    fresh_ = true;
    return *this;
  }
  Json& raw_close(const char* c) {
    s_ += c;
    fresh_ = false;
    return *this;
  }
  std::string s_;
  bool fresh_ = true;
};

// ---- helpers ------------------------------------------------------------------------------------
struct Globals {
  std::string port;
  std::uint32_t baud = 1'000'000;
  bool json = false;
  double timeout_ms = 5.0;
  int retries = 1;
  bool fix_latency = false;
};

std::optional<long> value_of(std::span<const std::uint8_t> data) {
  if (data.size() == 1) return data[0];
  if (data.size() == 2) return proto::read_word(data.data());
  return std::nullopt;
}

int bus_failure_code(const TxResult& r) {
  return r.status == TxStatus::LinkError ? kPort : r.status == TxStatus::InvalidArgument ? kUsage : kBusFailure;
}

void require(const TxResult& r) {
  if (!r.ok()) throw Failure{bus_failure_code(r), r.message()};
}

// A write whose status reply carries error bits was refused by the device.
void require_accepted(const TxResult& r) {
  require(r);
  if (r.has_device_error()) throw Failure{kBusFailure, r.message()};
}

void check_interrupted() {
  if (g_stop) throw Failure{kInterrupted, "interrupted"};
}

// Sleeps until `t` unless a signal arrives. Returns false when interrupted.
bool sleep_until(std::chrono::steady_clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  while (!g_stop) {
    const int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (r == 0) return true;
    if (r != EINTR) return true;
  }
  return false;
}

std::string error_suffix(std::uint8_t error) {
  return error ? " [status error: " + proto::describe_error(error) + "]" : std::string();
}

// ---- commands -----------------------------------------------------------------------------------
int cmd_ping(BusMaster& bus, const Globals& g, std::uint8_t id) {
  const TxResult r = bus.ping(id);
  require(r);
  if (g.json) {
    Json j;
    j.open_obj().key("id").num(id).key("ok").boolean(true).key("error").num(r.error);
    j.key("error_flags").str(proto::describe_error(r.error)).key("elapsed_ms").num_d(r.elapsed.count() / 1000.0);
    j.close_obj();
    std::cout << j.text() << '\n';
  } else {
    std::printf("ID %u: ping ok (%.2f ms)%s\n", id, r.elapsed.count() / 1000.0, error_suffix(r.error).c_str());
  }
  return kOk;
}

int cmd_scan(BusMaster& bus, const Globals& g, std::uint8_t first, std::uint8_t last) {
  struct Found {
    std::uint8_t id;
    std::optional<std::uint16_t> model;
    std::optional<std::uint8_t> firmware;
    std::uint8_t error;
  };
  std::vector<Found> found;
  std::vector<std::string> problems;
  for (unsigned id = first; id <= last; ++id) {
    check_interrupted();
    const TxResult r = bus.ping(static_cast<std::uint8_t>(id));
    if (r.status == TxStatus::LinkError) throw Failure{kPort, r.message()};
    if (r.status == TxStatus::Corrupt || r.status == TxStatus::WrongId || r.status == TxStatus::BadReply) {
      problems.push_back(r.message());
      continue;
    }
    if (!r.ok()) continue;
    Found f{static_cast<std::uint8_t>(id), std::nullopt, std::nullopt, r.error};
    std::uint16_t model = 0;
    if (bus.read_word(f.id, proto::common::kModelNumber, model).ok()) f.model = model;
    std::uint8_t fw = 0;
    if (bus.read_byte(f.id, proto::common::kVersion, fw).ok()) f.firmware = fw;
    found.push_back(f);
    if (!g.json) {
      std::printf("ID %3u: %s", f.id, f.model ? std::string(proto::model_name(*f.model)).c_str() : "? (model unreadable)");
      if (f.model) std::printf(" (model %u", *f.model);
      if (f.model && f.firmware) std::printf(", firmware 0x%02X", *f.firmware);
      if (f.model) std::printf(")");
      std::printf("%s\n", error_suffix(f.error).c_str());
      std::fflush(stdout);
    }
  }
  if (g.json) {
    Json j;
    j.open_obj().key("first").num(first).key("last").num(last).key("devices").open_arr();
    for (const auto& f : found) {
      j.open_obj().key("id").num(f.id);
      if (f.model) j.key("model").num(*f.model).key("model_name").str(proto::model_name(*f.model));
      if (f.firmware) j.key("firmware").num(*f.firmware);
      j.key("error").num(f.error).close_obj();
    }
    j.close_arr().key("problems").open_arr();
    for (const auto& p : problems) j.str(p);
    j.close_arr().close_obj();
    std::cout << j.text() << '\n';
  } else {
    for (const auto& p : problems) std::printf("%s\n", p.c_str());
    std::printf("%zu device(s) found in ID %u..%u\n", found.size(), first, last);
  }
  if (found.empty())
    throw Failure{kBusFailure, "no device answered in ID " + std::to_string(first) + ".." + std::to_string(last) +
                                   " (DXL power off? try: dxl --port PORT power on; wrong baud?)"};
  return kOk;
}

void print_read(const Globals& g, std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> data,
                const TxResult& r, std::optional<long> seq = std::nullopt, double t_ms = 0, bool refresh = false) {
  const auto value = value_of(data);
  if (g.json) {
    Json j;
    j.open_obj();
    if (seq) j.key("seq").num(*seq).key("t_ms").num_d(t_ms);
    j.key("id").num(id).key("address").num(address).key("length").num(static_cast<long long>(data.size()));
    j.key("hex").str(proto::to_hex(data)).key("bytes").bytes(data);
    if (value) j.key("value").num(*value);
    j.key("error").num(r.error).key("error_flags").str(proto::describe_error(r.error));
    j.close_obj();
    std::cout << j.text() << '\n' << std::flush;
    return;
  }
  std::string line = "ID " + std::to_string(id) + " @" + std::to_string(address) + " [" +
                     std::to_string(data.size()) + "]: " + proto::to_hex(data);
  if (value) line += " = " + std::to_string(*value);
  line += error_suffix(r.error);
  if (refresh)
    std::cout << "\r\033[K" << line << std::flush;
  else
    std::cout << line << '\n' << std::flush;
}

void check_range(std::uint8_t address, unsigned long length) {
  if (length == 0 || length > proto::kMaxParams) usage("bad LEN " + std::to_string(length) + ": 1..253 bytes");
  if (address + length > 256) usage("ADDR + LEN runs past address 255");
}

int cmd_read(BusMaster& bus, const Globals& g, std::uint8_t id, std::uint8_t address, std::uint8_t length) {
  std::vector<std::uint8_t> data(length);
  const TxResult r = bus.read(id, address, data);
  require(r);
  print_read(g, id, address, data, r);
  return kOk;
}

int cmd_write(BusMaster& bus, const Globals& g, std::uint8_t id, std::uint8_t address,
              const std::vector<std::uint8_t>& data) {
  const TxResult r = bus.write(id, address, data);
  require_accepted(r);
  if (g.json) {
    Json j;
    j.open_obj().key("id").num(id).key("address").num(address).key("bytes").bytes(data);
    j.key("broadcast").boolean(id == proto::kBroadcastId).key("ok").boolean(true).close_obj();
    std::cout << j.text() << '\n';
  } else if (id == proto::kBroadcastId) {
    std::printf("broadcast: wrote %zu byte(s) at %u: %s (no reply expected)\n", data.size(), address,
                proto::to_hex(data).c_str());
  } else {
    std::printf("ID %u: wrote %zu byte(s) at %u: %s\n", id, data.size(), address, proto::to_hex(data).c_str());
  }
  return kOk;
}

int cmd_dump(BusMaster& bus, const Globals& g, std::uint8_t id) {
  std::uint16_t model = 0;
  require(bus.read_word(id, proto::common::kModelNumber, model));
  const proto::ControlTable* table = proto::table_for_model(model);
  if (!table) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "ID %u: unknown model %u (0x%04X), cannot decode its table (use: dxl read)", id,
                  model, model);
    throw Failure{kBusFailure, buf};
  }
  std::vector<std::uint8_t> data(table->length);
  const TxResult r = bus.read(id, 0, data);
  require(r);
  if (g.json) {
    Json j;
    j.open_obj().key("id").num(id).key("model").num(model).key("model_name").str(table->device);
    j.key("error").num(r.error).key("registers").open_arr();
    for (const auto& reg : table->registers) {
      if (reg.address + reg.size > data.size()) continue;
      const long v = reg.size == 2 ? proto::read_word(&data[reg.address]) : data[reg.address];
      j.open_obj().key("name").str(reg.name).key("address").num(reg.address).key("size").num(reg.size);
      j.key("value").num(v).key("unit").str(reg.unit);
      j.key("access").str(reg.access == proto::Access::ReadWrite ? "rw" : "r").close_obj();
    }
    j.close_arr().close_obj();
    std::cout << j.text() << '\n';
    return kOk;
  }
  std::printf("ID %u: %.*s (model %u)%s\n", id, static_cast<int>(table->device.size()), table->device.data(), model,
              error_suffix(r.error).c_str());
  std::printf("%4s  %-26s %2s  %6s  %s\n", "addr", "name", "rw", "value", "unit");
  for (const auto& reg : table->registers) {
    if (reg.address + reg.size > data.size()) continue;
    const long v = reg.size == 2 ? proto::read_word(&data[reg.address]) : data[reg.address];
    std::printf("%4u  %-26.*s %2s  %6ld  %.*s\n", reg.address, static_cast<int>(reg.name.size()), reg.name.data(),
                reg.access == proto::Access::ReadWrite ? "rw" : "r", v, static_cast<int>(reg.unit.size()),
                reg.unit.data());
  }
  return kOk;
}

int cmd_power(BusMaster& bus, const Globals& g, bool on) {
  const TxResult r = bus.write_byte(proto::cm730::kId, proto::cm730::kDxlPower, on ? 1 : 0);
  require_accepted(r);
  if (g.json)
    std::cout << Json().open_obj().key("power").boolean(on).key("ok").boolean(true).close_obj().text() << '\n';
  else
    std::printf("CM730 (ID %u): DXL power %s\n", proto::cm730::kId, on ? "on" : "off");
  return kOk;
}

int cmd_torque(BusMaster& bus, const Globals& g, const std::string& who, bool on) {
  const std::uint8_t id = who == "all" ? proto::kBroadcastId : parse_id(who);
  const TxResult r = bus.write_byte(id, proto::mx28::kTorqueEnable, on ? 1 : 0);
  require_accepted(r);
  if (g.json) {
    Json j;
    j.open_obj().key("target").str(who).key("torque").boolean(on).key("ok").boolean(true).close_obj();
    std::cout << j.text() << '\n';
  } else {
    std::printf("%s: torque %s\n", id == proto::kBroadcastId ? "all (broadcast)" : ("ID " + who).c_str(),
                on ? "on" : "off");
  }
  return kOk;
}

int cmd_monitor(BusMaster& bus, const Globals& g, std::uint8_t id, std::uint8_t address, std::uint8_t length,
                long interval_ms, long count) {
  std::vector<std::uint8_t> data(length);
  const bool refresh = !g.json && ::isatty(STDOUT_FILENO);
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  long done = 0, failed = 0;
  std::string last_error;
  while (!g_stop && (count == 0 || done < count)) {
    const TxResult r = bus.read(id, address, data);
    const double t_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ++done;
    if (r.status == TxStatus::LinkError) throw Failure{kPort, r.message()};
    if (r.ok()) {
      print_read(g, id, address, data, r, done, t_ms, refresh);
    } else {
      ++failed;
      last_error = r.message();
      if (g.json)
        std::cout << Json().open_obj().key("seq").num(done).key("t_ms").num_d(t_ms).key("id").num(id)
                         .key("failure").str(last_error).close_obj().text()
                  << '\n' << std::flush;
      else
        std::cout << (refresh ? "\r\033[K" : "") << last_error << (refresh ? "" : "\n") << std::flush;
    }
    if (count != 0 && done >= count) break;
    next += std::chrono::milliseconds(interval_ms);
    if (!sleep_until(next)) break;
  }
  if (refresh) std::cout << '\n';
  if (failed)
    throw Failure{kBusFailure, std::to_string(failed) + " of " + std::to_string(done) + " reads failed; last: " + last_error};
  return kOk;  // Ctrl-C is the normal way to end a live monitor
}

}  // namespace

int main(int argc, char** argv) {
  install_signals();
  Globals g;
  CLI::App app{"dxl: Dynamixel 1.0 bench tool (CM730 / MX-28 / FSR)", "dxl"};
  app.option_defaults()->always_capture_default();
  app.add_option("--port,-p", g.port, "serial port or pty, e.g. /dev/ttyUSB0 or /dev/pts/3");
  app.add_option("--baud,-b", g.baud, "line rate in bps (1000000 = DARwIn-OP default)");
  app.add_flag("--json", g.json, "print JSON (one object; one per line for monitor)");
  app.add_option("--timeout-ms", g.timeout_ms,
                 "fixed margin per attempt added to the byte-time budget (see hil/README.md)");
  app.add_option("--retries", g.retries, "extra attempts for unicast transactions");
  app.add_flag("--fix-latency", g.fix_latency, "lower the FTDI latency timer to 1 ms if it is higher (needs permission)");
  app.require_subcommand(1);
  app.fallthrough();

  std::vector<std::string> scan_range;
  auto* scan = app.add_subcommand("scan", "ping IDs FIRST..LAST (default 0..253), print model names");
  scan->add_option("range", scan_range, "FIRST LAST")->expected(0, 2);

  std::string ping_id;
  auto* ping = app.add_subcommand("ping", "ping one ID");
  ping->add_option("ID", ping_id)->required();

  std::string rd_id, rd_addr, rd_len;
  auto* read = app.add_subcommand("read", "read LEN bytes at ADDR (1- and 2-byte reads also print the value)");
  read->add_option("ID", rd_id)->required();
  read->add_option("ADDR", rd_addr)->required();
  read->add_option("LEN", rd_len)->required();

  std::string wr_id, wr_addr;
  std::vector<std::string> wr_bytes;
  auto* write = app.add_subcommand("write", "write BYTE... at ADDR (ID 254 = broadcast)");
  write->add_option("ID", wr_id)->required();
  write->add_option("ADDR", wr_addr)->required();
  write->add_option("BYTE", wr_bytes)->required()->expected(1, 250);

  std::string dump_id;
  auto* dump = app.add_subcommand("dump", "read and decode the whole control table");
  dump->add_option("ID", dump_id)->required();

  std::string power_state;
  auto* power = app.add_subcommand("power", "CM730 DXL power (servo rail) on|off");
  power->add_option("STATE", power_state, "on|off")->required();

  std::string torque_who, torque_state;
  auto* torque = app.add_subcommand("torque", "torque enable ID|all on|off");
  torque->add_option("TARGET", torque_who, "ID or all")->required();
  torque->add_option("STATE", torque_state, "on|off")->required();

  std::string mon_id, mon_addr, mon_len;
  long interval_ms = 100, count = 0;
  auto* monitor = app.add_subcommand("monitor", "read ADDR LEN repeatedly (Ctrl-C to stop)");
  monitor->add_option("ID", mon_id)->required();
  monitor->add_option("ADDR", mon_addr)->required();
  monitor->add_option("LEN", mon_len)->required();
  monitor->add_option("--interval-ms", interval_ms, "time between reads")->check(CLI::Range(1L, 3'600'000L));
  monitor->add_option("--count", count, "stop after N reads (0 = until Ctrl-C)")->check(CLI::Range(0L, 1000000000L));

  TapArgs tap_args;
  auto* tap = app.add_subcommand("tap", "forward and record the bus between a host program and the robot (--port)");
  tap->add_option("--pty", tap_args.pty, "offer the host a pty: PATH becomes a symlink to its slave");
  tap->add_option("--host", tap_args.host, "or: the serial port the host is on");
  tap->add_option("--out,-o", tap_args.out, "the recording to write (never overwritten)");

  std::string decode_file;
  bool decode_hex = false;
  auto* decode = app.add_subcommand("decode", "list the packets of a recording, one per line");
  decode->add_option("FILE", decode_file)->required();
  decode->add_flag("--hex", decode_hex, "also print each packet's bytes");

  ReplayArgs replay_args;
  auto* replay = app.add_subcommand("replay", "send a recording's requests to --port and compare the replies");
  replay->add_option("FILE", replay_args.file)->required();
  replay->add_option("--wait-ms", replay_args.wait_ms, "longest wait for the replies the recording got")
      ->check(CLI::Range(1L, 60'000L));
  replay->add_option("--listen-ms", replay_args.listen_ms, "how long to listen where the recording got no reply")
      ->check(CLI::Range(0L, 60'000L));
  replay->add_option("--max-differences", replay_args.max_differences, "stop after N differences (0 = never)")
      ->check(CLI::Range(0L, 1'000'000'000L));

  ImuCalibrateArgs imu_args;
  std::string imu_clock = "realtime";
  auto* imu_cal = app.add_subcommand("imu-calibrate", "guided IMU calibration: gyro dps/count from two turns, accelerometer "
                                                      "zero and counts per g from six poses; writes darwin-walk config keys");
  imu_cal->add_flag("--scripted", imu_args.scripted, "no prompts: each step starts when the robot moves (darwin-sim's "
                                                     "assets/scenarios/imu-calibration.yaml)");
  imu_cal->add_option("--angle-deg", imu_args.angle_deg, "the known angle of each of the two turns")->check(CLI::Range(1.0, 3600.0));
  imu_cal->add_option("--out,-o", imu_args.out, "write the YAML here (temporary file, then renamed); default: print it");
  imu_cal->add_option("--samples", imu_args.samples, "also write every sample read as CSV (t, GYRO_X..ACCEL_Z), even "
                                                     "when the calibration fails");
  imu_cal->add_option("--clock", imu_clock, "realtime: sample every --period-ms by the clock; lockstep: as fast as the "
                                            "replies come, sample k at k * period (darwin-sim --clock lockstep)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  imu_cal->add_option("--period-ms", imu_args.period_ms, "sample period (lockstep: darwin-sim's --period)")->check(CLI::Range(1.0, 100.0));
  imu_cal->add_option("--still-s", imu_args.still_s, "a still window this long gives each pose")->check(CLI::Range(0.2, 10.0));
  imu_cal->add_option("--timeout-s", imu_args.timeout_s, "longest wait for motion or stillness in a step")->check(CLI::Range(1.0, 600.0));

  try {
    app.parse(argc, argv);
    imu_args.lockstep = imu_clock == "lockstep";
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (!app.get_subcommands().size()) {
      // Name the first stray word: "frob" is an unknown command, not a missing one.
      for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a.empty() || a[0] == '-') {
          if (a == "--port" || a == "-p" || a == "--baud" || a == "-b" || a == "--timeout-ms" || a == "--retries") ++i;
          continue;
        }
        std::cerr << "dxl: error: unknown command '" << a
                  << "' (commands: scan ping read write dump power torque monitor tap decode replay imu-calibrate; see dxl --help)\n";
        return kUsage;
      }
    }
    std::cerr << "dxl: error: " << one_line(e.what()) << " (see dxl --help)\n";
    return kUsage;
  }

  try {
    // Validate every argument before touching the port.
    if ((*tap || *decode || *replay) && g.json) usage("--json is not available for tap, decode and replay");
    if (*decode) return cmd_decode(decode_file, decode_hex);  // a file, no port
    if (g.port.empty()) usage("--port PATH is required (e.g. --port /dev/ttyUSB0)");
    if (g.baud == 0) usage("--baud must be positive");
    if (g.timeout_ms < 0 || g.timeout_ms > 60'000) usage("--timeout-ms must be 0..60000");
    if (g.retries < 0 || g.retries > 20) usage("--retries must be 0..20");
    const PortSettings port{g.port, g.baud, g.fix_latency};
    if (*tap) return cmd_tap(port, tap_args);
    if (*replay) return cmd_replay(port, replay_args);
    if (*imu_cal) return cmd_imu_calibrate(port, imu_args, g.json, g.timeout_ms, g.retries);

    std::uint8_t id = 0, address = 0, length = 0;
    std::vector<std::uint8_t> bytes;
    std::uint8_t first = 0, last = proto::kMaxDeviceId;
    bool on = false;
    if (*scan) {
      if (scan_range.size() == 1) usage("scan takes no range or FIRST LAST");
      if (scan_range.size() == 2) {
        first = parse_id(scan_range[0]);
        last = parse_id(scan_range[1]);
        if (first > last) usage("scan range FIRST must not be above LAST");
      }
    } else if (*ping) {
      id = parse_id(ping_id);
    } else if (*read) {
      id = parse_id(rd_id);
      address = static_cast<std::uint8_t>(parse_number(rd_addr, 255, "ADDR"));
      const auto len = parse_number(rd_len, 253, "LEN");
      check_range(address, len);
      length = static_cast<std::uint8_t>(len);
    } else if (*write) {
      id = parse_id(wr_id, true);
      address = static_cast<std::uint8_t>(parse_number(wr_addr, 255, "ADDR"));
      for (const auto& b : wr_bytes) bytes.push_back(static_cast<std::uint8_t>(parse_number(b, 255, "BYTE")));
      check_range(address, bytes.size());
    } else if (*dump) {
      id = parse_id(dump_id);
    } else if (*power) {
      on = parse_on_off(power_state);
    } else if (*torque) {
      if (torque_who != "all") parse_id(torque_who);
      on = parse_on_off(torque_state);
    } else if (*monitor) {
      id = parse_id(mon_id);
      address = static_cast<std::uint8_t>(parse_number(mon_addr, 255, "ADDR"));
      const auto len = parse_number(mon_len, 253, "LEN");
      check_range(address, len);
      length = static_cast<std::uint8_t>(len);
    }

    SerialOptions options;
    options.baud = g.baud;
    options.fix_latency_timer = g.fix_latency;
    auto opened = SerialLink::open(g.port, options);
    if (!opened.link) throw Failure{kPort, opened.status.message};
    BusMasterConfig config;
    config.retries = g.retries;
    config.timing.margin = std::chrono::microseconds(static_cast<std::int64_t>(g.timeout_ms * 1000.0));
    BusMaster bus(*opened.link, config);

    int rc = kOk;
    if (*scan) rc = cmd_scan(bus, g, first, last);
    else if (*ping) rc = cmd_ping(bus, g, id);
    else if (*read) rc = cmd_read(bus, g, id, address, length);
    else if (*write) rc = cmd_write(bus, g, id, address, bytes);
    else if (*dump) rc = cmd_dump(bus, g, id);
    else if (*power) rc = cmd_power(bus, g, on);
    else if (*torque) rc = cmd_torque(bus, g, torque_who, on);
    else if (*monitor) rc = cmd_monitor(bus, g, id, address, length, interval_ms, count);
    std::cout.flush();
    return rc;
  } catch (const Failure& f) {
    std::cout.flush();
    std::cerr << "dxl: error: " << one_line(f.message) << '\n';
    return f.code;
  } catch (const std::exception& e) {
    std::cerr << "dxl: error: " << one_line(e.what()) << '\n';
    return kBusFailure;
  }
}
