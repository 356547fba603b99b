// Process tests: the built `dxl` binary against a scripted peer on a real pty.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <string>
#include <vector>

#include "darwin/protocols/control_table.hpp"
#include "process.hpp"
#include "scripted_peer.hpp"

#ifndef DXL_BINARY
#error "DXL_BINARY must be defined by CMake"
#endif

namespace {

using namespace std::chrono_literals;
namespace proto = darwin::protocols;
using darwin::hil::test::line_count;
using darwin::hil::test::ProcessResult;
using darwin::hil::test::Response;
using darwin::hil::test::run_process;
using darwin::hil::test::ScriptedPeer;
using darwin::hil::test::with_bad_checksum;

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

// Minimal JSON syntax check (objects, arrays, strings, numbers, true/false/null): enough to prove that
// --json prints exactly one well-formed value per line.
class JsonCheck {
 public:
  explicit JsonCheck(const std::string& s) : s_(s) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool lit(const char* w) {
    const std::string t = w;
    if (s_.compare(i_, t.size(), t) != 0) return false;
    i_ += t.size();
    return true;
  }
  bool str() {
    if (s_[i_] != '"') return false;
    for (++i_; i_ < s_.size(); ++i_) {
      if (s_[i_] == '\\') {
        ++i_;
        continue;
      }
      if (s_[i_] == '"') {
        ++i_;
        return true;
      }
      if (static_cast<unsigned char>(s_[i_]) < 0x20) return false;
    }
    return false;
  }
  bool num() {
    const std::size_t st = i_;
    if (s_[i_] == '-') ++i_;
    while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' || s_[i_] == 'e' ||
                              s_[i_] == 'E' || s_[i_] == '+' || s_[i_] == '-'))
      ++i_;
    return i_ > st;
  }
  bool value() {
    ws();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      ws();
      if (s_[i_] == '}') return ++i_, true;
      for (;;) {
        ws();
        if (!str()) return false;
        ws();
        if (s_[i_++] != ':') return false;
        if (!value()) return false;
        ws();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_] == '}') return ++i_, true;
        return false;
      }
    }
    if (c == '[') {
      ++i_;
      ws();
      if (s_[i_] == ']') return ++i_, true;
      for (;;) {
        if (!value()) return false;
        ws();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_] == ']') return ++i_, true;
        return false;
      }
    }
    if (c == '"') return str();
    if (c == 't') return lit("true");
    if (c == 'f') return lit("false");
    if (c == 'n') return lit("null");
    return num();
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

class DxlProcess : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(peer.ok()) << peer.error(); }

  ProcessResult dxl(std::vector<std::string> args, std::chrono::milliseconds timeout = 20s,
                    std::chrono::milliseconds interrupt_after = 0ms) {
    std::vector<std::string> argv{DXL_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv, timeout, interrupt_after);
  }
  ProcessResult dxl_port(std::vector<std::string> args, std::chrono::milliseconds timeout = 20s,
                         std::chrono::milliseconds interrupt_after = 0ms) {
    std::vector<std::string> a{"--port", peer.slave_path(), "--timeout-ms", "250"};  // loaded CI
    a.insert(a.end(), args.begin(), args.end());
    return dxl(a, timeout, interrupt_after);
  }
  static void expect_failure_line(const ProcessResult& r, const std::string& what) {
    EXPECT_FALSE(r.timed_out);
    EXPECT_NE(r.exit_code, 0) << r.out;
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(line_count(r.err), 1) << "stderr: " << r.err;
    EXPECT_TRUE(contains(r.err, "dxl: error: ")) << r.err;
    EXPECT_TRUE(contains(r.err, what)) << "stderr: " << r.err;
  }

  ScriptedPeer peer;
};

TEST_F(DxlProcess, PingSucceeds) {
  peer.add_mx28(1);
  auto r = dxl_port({"ping", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "ID 1: ping ok")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(DxlProcess, ReadPrintsHexAndDecimal) {
  peer.add_mx28(1);
  std::uint8_t pos[2];
  proto::write_word(pos, 2048);
  peer.poke(1, proto::mx28::kPresentPosition, pos);
  auto r = dxl_port({"read", "1", std::to_string(proto::mx28::kPresentPosition), "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "00 08 = 2048")) << r.out;
  r = dxl_port({"read", "1", std::to_string(proto::common::kId), "1"});
  EXPECT_TRUE(contains(r.out, "01 = 1")) << r.out;
}

TEST_F(DxlProcess, ScanFindsTheScriptedIds) {
  peer.add_mx28(1);
  peer.add_mx28(3);
  peer.add_cm730();
  auto r = dxl_port({"--retries", "0", "scan", "0", "5"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "ID   1: MX-28 (model 29, firmware 0x1E)")) << r.out;
  EXPECT_TRUE(contains(r.out, "ID   3: MX-28")) << r.out;
  EXPECT_FALSE(contains(r.out, "ID   2")) << r.out;
  EXPECT_TRUE(contains(r.out, "2 device(s) found")) << r.out;
  r = dxl_port({"--retries", "0", "--json", "scan", "199", "201"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(JsonCheck(r.out).valid()) << r.out;
  EXPECT_TRUE(contains(r.out, "\"id\":200,\"model\":29440,\"model_name\":\"CM-730\"")) << r.out;
}

TEST_F(DxlProcess, ScanWithNothingThereFails) {
  auto r = dxl_port({"--retries", "0", "scan", "10", "12"});
  expect_failure_line(r, "no device answered in ID 10..12");
}

TEST_F(DxlProcess, JsonOutputsParse) {
  peer.add_mx28(1);
  peer.add_cm730();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--json", "ping", "1"},
           {"--json", "read", "1", "36", "2"},
           {"--json", "dump", "1"},
           {"--json", "dump", "200"},
           {"--json", "write", "1", "25", "1"},
           {"--json", "power", "on"},
           {"--json", "torque", "all", "off"}}) {
    auto r = dxl_port(args);
    EXPECT_EQ(r.exit_code, 0) << args[1] << ": " << r.err;
    EXPECT_EQ(line_count(r.out), 1) << r.out;
    EXPECT_TRUE(JsonCheck(r.out).valid()) << r.out;
  }
  auto r = dxl_port({"--json", "read", "1", "36", "2"});
  EXPECT_TRUE(contains(r.out, "\"value\":")) << r.out;
}

TEST_F(DxlProcess, DumpDecodesTheTable) {
  peer.add_mx28(1);
  std::uint8_t pos[2];
  proto::write_word(pos, 1234);
  peer.poke(1, proto::mx28::kPresentPosition, pos);
  auto r = dxl_port({"dump", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto* reg = proto::mx28_table().at(proto::mx28::kPresentPosition);
  ASSERT_NE(reg, nullptr);
  EXPECT_TRUE(contains(r.out, std::string(reg->name))) << r.out;
  EXPECT_TRUE(contains(r.out, "1234")) << r.out;
  EXPECT_TRUE(contains(r.out, "MX-28")) << r.out;
}

TEST_F(DxlProcess, WritePowerAndTorqueReachTheDevices) {
  peer.add_mx28(1);
  peer.add_mx28(2);
  peer.add_cm730();
  auto r = dxl_port({"write", "1", std::to_string(proto::mx28::kGoalPosition), "0x00", "0x04"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(proto::read_word(&peer.table(1)[proto::mx28::kGoalPosition]), 0x400);
  r = dxl_port({"power", "on"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(peer.table(proto::cm730::kId)[proto::cm730::kDxlPower], 1);
  r = dxl_port({"torque", "all", "on"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(peer.wait_for_requests(3, 1s));
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(peer.table(1)[proto::mx28::kTorqueEnable], 1);
  EXPECT_EQ(peer.table(2)[proto::mx28::kTorqueEnable], 1);
  r = dxl_port({"torque", "2", "off"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(peer.table(2)[proto::mx28::kTorqueEnable], 0);
}

TEST_F(DxlProcess, WriteRefusedByTheDeviceFails) {
  peer.set_script([](const proto::Frame& f, std::optional<Response>) -> std::optional<Response> {
    return Response{darwin::hil::test::status_packet(f.id, proto::error_bit::kRange)};
  });
  auto r = dxl_port({"write", "1", "30", "255", "255"});
  expect_failure_line(r, "ID 1: status error: range");
}

TEST_F(DxlProcess, TimeoutIsOneLineAndNonZero) {
  auto r = dxl_port({"--retries", "1", "ping", "9"});
  expect_failure_line(r, "ID 9: no reply within");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "2 attempts")) << r.err;
}

TEST_F(DxlProcess, CorruptReplyIsOneLineAndNonZero) {
  peer.add_mx28(1);
  peer.set_script([](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    if (def) def->bytes = with_bad_checksum(def->bytes);
    return def;
  });
  auto r = dxl_port({"read", "1", "36", "2"});
  expect_failure_line(r, "ID 1: corrupt reply (checksum");
  EXPECT_EQ(r.exit_code, 1);
}

TEST_F(DxlProcess, BadArgumentsAreOneLineAndExitTwo) {
  struct Case {
    std::vector<std::string> args;
    std::string what;
  };
  const std::string port = peer.slave_path();
  for (const auto& c : std::vector<Case>{
           {{"--port", port, "ping", "abc"}, "bad ID 'abc'"},
           {{"--port", port, "ping", "254"}, "out of range 0..253"},
           {{"--port", port, "ping", "300"}, "out of range"},
           {{"--port", port, "read", "1", "36"}, "LEN is required"},
           {{"--port", port, "read", "1", "250", "10"}, "past address 255"},
           {{"--port", port, "frobnicate"}, "unknown command 'frobnicate'"},
           {{"--port", port}, "subcommand is required"},
           {{"ping", "1"}, "--port PATH is required"},
           {{"--port", port, "power", "maybe"}, "expected on or off"},
           {{"--port", port, "--baud", "fast", "ping", "1"}, "--baud"},
           {{"--port", port, "monitor", "1", "36", "2", "--interval-ms", "0"}, "--interval-ms"},
       }) {
    auto r = dxl(c.args);
    SCOPED_TRACE(testing::PrintToString(c.args));
    expect_failure_line(r, c.what);
    EXPECT_EQ(r.exit_code, 2);
  }
  EXPECT_EQ(peer.request_count(), 0u) << "bad arguments must not reach the bus";
}

TEST_F(DxlProcess, PortProblemsExitThree) {
  auto r = dxl({"--port", "/dev/no-such-serial-port", "ping", "1"});
  expect_failure_line(r, "no such port");
  EXPECT_EQ(r.exit_code, 3);
  r = dxl({"--port", "/dev/null", "ping", "1"});
  expect_failure_line(r, "not a tty");
  EXPECT_EQ(r.exit_code, 3);
}

TEST_F(DxlProcess, HelpExitsZero) {
  auto r = dxl({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.out, "monitor")) << r.out;
}

TEST_F(DxlProcess, MonitorWithCountForScripts) {
  peer.add_mx28(1);
  auto r = dxl_port({"--json", "monitor", "1", "36", "2", "--interval-ms", "5", "--count", "4"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(line_count(r.out), 4) << r.out;
  std::size_t start = 0;
  for (int i = 0; i < 4; ++i) {
    const auto end = r.out.find('\n', start);
    ASSERT_NE(end, std::string::npos);
    EXPECT_TRUE(JsonCheck(r.out.substr(start, end - start)).valid()) << r.out.substr(start, end - start);
    start = end + 1;
  }
  r = dxl_port({"monitor", "1", "36", "2", "--interval-ms", "5", "--count", "3"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(line_count(r.out), 3) << r.out;
}

TEST_F(DxlProcess, MonitorStopsCleanlyOnCtrlC) {
  peer.add_mx28(1);
  auto r = dxl_port({"monitor", "1", "36", "2", "--interval-ms", "20"}, 10s, 600ms);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(line_count(r.out), 3) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(DxlProcess, DeviceVanishingMidMonitorIsATypedError) {
  peer.add_mx28(1);
  std::thread killer([&] {
    peer.wait_for_requests(3, 5s);
    peer.vanish();
  });
  auto r = dxl_port({"monitor", "1", "36", "2", "--interval-ms", "10"}, 10s);
  killer.join();
  expect_failure_line(r, "vanished");
  EXPECT_EQ(r.exit_code, 3);
}

}  // namespace
