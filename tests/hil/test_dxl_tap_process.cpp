// Process tests of `dxl tap`, `dxl decode` and `dxl replay`: the built binary between a host (this
// test, through the offered pty or a serial-like pty) and a scripted peer as the robot.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "process.hpp"
#include "recording_link_options.hpp"
#include "scripted_peer.hpp"

#ifndef DXL_BINARY
#error "DXL_BINARY must be defined by CMake"
#endif

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace hil = darwin::hil;
namespace proto = darwin::protocols;
using darwin::hil::test::BackgroundProcess;
using darwin::hil::test::line_count;
using darwin::hil::test::ProcessResult;
using darwin::hil::test::run_process;
using darwin::hil::test::ScriptedPeer;

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using darwin::hil::test::patient;
using darwin::hil::test::quiet;

class DxlTap : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(peer.ok()) << peer.error();
    peer.add_cm730();
    peer.add_mx28(1);
    peer.add_mx28(2);
    std::string t = (fs::temp_directory_path() / "dxl-tap-XXXXXX").string();
    ASSERT_TRUE(::mkdtemp(t.data()));
    dir = t;
    tap_link = dir + "/tap";
    recording = dir + "/rec.tap";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }

  static ProcessResult dxl(std::vector<std::string> args) {
    args.insert(args.begin(), DXL_BINARY);
    return run_process(args, 20s);
  }
  // dxl tap in the background; waits until it offers the pty.
  std::unique_ptr<BackgroundProcess> start_tap(std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{DXL_BINARY, "--port", peer.slave_path(), "tap", "--out", recording};
    if (extra.empty()) extra = {"--pty", tap_link};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto p = std::make_unique<BackgroundProcess>(argv, dir, "tap" + std::to_string(taps++));
    const auto end = std::chrono::steady_clock::now() + 10s;
    std::error_code ec;
    while (extra[0] == "--pty" && !fs::is_symlink(tap_link, ec) && p->running() &&
           std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(2ms);
    while (extra[0] != "--pty" && !fs::exists(recording) && p->running() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(2ms);
    return p;
  }
  // A host session through the offered pty: ping, read, bulk read.
  void host_session() {
    auto link = hil::SerialLink::open(tap_link, quiet());
    ASSERT_TRUE(link.link) << link.status.message;
    hil::BusMaster bus(*link.link, patient());
    EXPECT_TRUE(bus.ping(proto::cm730::kId).ok());
    std::uint16_t v = 0;
    EXPECT_TRUE(bus.read_word(1, proto::mx28::kPresentPosition, v).ok());
    const std::vector<proto::BulkReadEntry> entries{{proto::cm730::kId, proto::cm730::kBulkReadStart, 10},
                                                    {1, proto::mx28::kBulkReadStart, proto::mx28::kBulkReadLength},
                                                    {2, proto::mx28::kBulkReadStart, proto::mx28::kBulkReadLength}};
    hil::BulkRead plan(entries);
    EXPECT_TRUE(bus.bulk_read(plan).ok());
  }
  static void expect_one_error_line(const ProcessResult& r, const std::string& what) {
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(line_count(r.err), 1) << "stderr: " << r.err;
    EXPECT_TRUE(contains(r.err, "dxl: error: ")) << r.err;
    EXPECT_TRUE(contains(r.err, what)) << "stderr: " << r.err;
  }

  ScriptedPeer peer;
  std::string dir, tap_link, recording;
  int taps = 0;
};

TEST_F(DxlTap, RecordsASessionAndEndsWhenTheHostHangsUp) {
  auto tap = start_tap();
  ASSERT_TRUE(fs::is_symlink(tap_link));
  host_session();
  const auto r = tap->wait(10s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "dxl tap: host hung up: " + tap_link + " was closed by its client")) << r.err;
  EXPECT_TRUE(contains(r.out, "host -> robot: 3 packets")) << r.out;
  EXPECT_TRUE(contains(r.out, "robot -> host: 5 packets")) << r.out;
  EXPECT_FALSE(fs::exists(fs::symlink_status(tap_link))) << "the offered pty's symlink is removed";

  const auto d = dxl({"decode", recording});
  EXPECT_EQ(d.exit_code, 0) << d.err;
  EXPECT_TRUE(d.err.empty()) << d.err;
  EXPECT_TRUE(contains(d.out, "host>  PING id 200")) << d.out;
  EXPECT_TRUE(contains(d.out, "robot< STATUS id 200 ok")) << d.out;
  EXPECT_TRUE(contains(d.out, "host>  READ id 1 @36 PRESENT_POSITION len 2")) << d.out;
  EXPECT_TRUE(contains(d.out, "host>  BULK_READ 3 devices (ID@ADDR/LEN): 200@24/10 1@36/6 2@36/6")) << d.out;
  EXPECT_TRUE(contains(d.out, "# host> BULK_READ 1, PING 1, READ 1; robot< STATUS 5; not packets: 0")) << d.out;
  EXPECT_TRUE(contains(d.out, "# end at ")) << d.out;
  EXPECT_EQ(line_count(d.out), 1 + 8 + 2) << d.out;  // header, 8 packets, two summary lines

  const auto hexed = dxl({"decode", "--hex", recording});
  EXPECT_TRUE(contains(hexed.out, "PING id 200  [FF FF C8 02 01 34]")) << hexed.out;
}

TEST_F(DxlTap, ReplayMatchesThenReportsAChangedReply) {
  auto tap = start_tap();
  host_session();
  ASSERT_EQ(tap->wait(10s).exit_code, 0);
  peer.clear_requests();

  auto r = dxl({"replay", recording, "--port", peer.slave_path()});  // --port after the command works too
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(contains(r.out, "3 of 3 requests sent, 5 replies compared: 0 differ, 0 missing, 0 extra")) << r.out;
  EXPECT_EQ(peer.request_count(), 3u);

  std::uint8_t pos[2];
  proto::write_word(pos, 0x0345);
  peer.poke(1, proto::mx28::kPresentPosition, pos);
  r = dxl({"--port", peer.slave_path(), "replay", recording});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  expect_one_error_line(r, "2 replies differ from the recording");
  EXPECT_TRUE(contains(r.out, "#4 STATUS id 1 (reply to #3 READ id 1): 3 of 8 bytes differ: @5 [PRESENT_POSITION] "))
      << r.out;
  EXPECT_TRUE(contains(r.out, "got 0x45")) << r.out;
  EXPECT_TRUE(contains(r.out, "(reply to #5 BULK_READ)")) << r.out;
  EXPECT_TRUE(contains(r.out, "2 differ, 0 missing")) << r.out;
}

TEST_F(DxlTap, SignalsEndTheTapCleanly) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    std::error_code ec;
    fs::remove(recording, ec);
    auto tap = start_tap();
    auto link = hil::SerialLink::open(tap_link, quiet());  // a host that stays connected
    ASSERT_TRUE(link.link);
    hil::BusMaster bus(*link.link, patient());
    EXPECT_TRUE(bus.ping(1).ok());
    tap->signal(sig);
    const auto r = tap->wait(10s);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string name = sig == SIGINT ? "SIGINT" : "SIGTERM";
    EXPECT_TRUE(contains(r.err, "dxl tap: interrupted (" + name + ")")) << r.err;
    EXPECT_TRUE(contains(slurp(recording), " interrupted (" + name + ")\n")) << "the end line";
    EXPECT_TRUE(contains(r.out, "host -> robot: 1 packets")) << r.out;
  }
}

TEST_F(DxlTap, KilledTapLeavesAValidRecording) {
  auto tap = start_tap();
  auto link = hil::SerialLink::open(tap_link, quiet());
  ASSERT_TRUE(link.link);
  hil::BusMaster bus(*link.link, patient());
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(bus.ping(1).ok());
  // The tap forwards a chunk before it records it: give it a moment to record the last reply, so
  // that the kill below, not the race, decides what the file holds.
  for (auto end = std::chrono::steady_clock::now() + 2s; std::chrono::steady_clock::now() < end;) {
    const auto text = slurp(recording);
    if (std::count(text.begin(), text.end(), '<') >= 20) break;
    std::this_thread::sleep_for(5ms);
  }
  tap->signal(SIGKILL);
  tap->wait(10s);
  const auto d = dxl({"decode", recording});
  EXPECT_EQ(d.exit_code, 0) << d.err;
  EXPECT_TRUE(contains(d.out, "# host> PING 20; robot< STATUS 20")) << d.out;
  EXPECT_TRUE(contains(d.out, "# no end line: the tap was stopped before it could write one")) << d.out;
}

TEST_F(DxlTap, EndsWhenTheRobotVanishes) {
  auto tap = start_tap();
  auto link = hil::SerialLink::open(tap_link, quiet());
  ASSERT_TRUE(link.link);
  hil::BusMaster bus(*link.link, patient());
  EXPECT_TRUE(bus.ping(1).ok());
  peer.vanish();
  const auto r = tap->wait(10s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "dxl tap: robot hung up: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "vanished")) << r.err;
  // ... and the host sees its port go away instead of waiting forever.
  EXPECT_FALSE(bus.ping(1).ok());
}

// --host: the host program is on a serial port of its own (here the slave of a pty whose master
// plays the host).
TEST_F(DxlTap, SerialPortOnTheHostSide) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  termios t{};
  ::tcgetattr(master, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(master, TCSANOW, &t);
  auto tap = start_tap({"--host", slave});
  ASSERT_TRUE(tap->running()) << tap->wait().err;
  std::this_thread::sleep_for(100ms);  // the tap configures the line before it reads
  proto::Bytes ping;
  proto::encode_ping(ping, 1);
  ASSERT_EQ(::write(master, ping.data(), ping.size()), static_cast<ssize_t>(ping.size()));
  proto::Bytes got;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (got.size() < 6 && std::chrono::steady_clock::now() < end) {
    pollfd p{master, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    std::uint8_t buf[64];
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) got.insert(got.end(), buf, buf + n);
  }
  EXPECT_EQ(proto::to_hex(got), "FF FF 01 02 00 FC");
  tap->signal(SIGTERM);
  const auto r = tap->wait(10s);
  ::close(master);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(slurp(recording), "\nhost " + slave + "\n"));
}

TEST_F(DxlTap, BadArgumentsAndPortsAreOneLine) {
  std::ofstream(dir + "/existing.tap") << "precious\n";
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string what;
  };
  const std::string port = peer.slave_path();
  for (const auto& c : std::vector<Case>{
           {{"--port", port, "tap", "--pty", tap_link}, 2, "tap needs --out FILE"},
           {{"--port", port, "tap", "--out", recording}, 2, "exactly one of --pty PATH"},
           {{"--port", port, "tap", "--pty", tap_link, "--host", port, "--out", recording}, 2, "exactly one of"},
           {{"tap", "--pty", tap_link, "--out", recording}, 2, "--port PATH is required"},
           {{"--port", port, "--json", "tap", "--pty", tap_link, "--out", recording}, 2, "--json"},
           {{"--port", port, "tap", "--pty", tap_link, "--out", dir + "/existing.tap"}, 1, "already exists"},
           {{"--port", "/dev/no-such-robot", "tap", "--pty", tap_link, "--out", recording}, 3, "no such port"},
           {{"--port", port, "tap", "--pty", dir + "/existing.tap", "--out", recording}, 3, "refusing to replace"},
           {{"--port", port, "replay", "--wait-ms", "0", recording}, 2, "--wait-ms"},
           {{"replay", recording}, 2, "--port PATH is required"},
       }) {
    SCOPED_TRACE(testing::PrintToString(c.args));
    const auto r = dxl(c.args);
    EXPECT_EQ(r.exit_code, c.code) << r.err;
    expect_one_error_line(r, c.what);
    EXPECT_FALSE(fs::exists(recording)) << "no recording is left behind";
    EXPECT_FALSE(fs::exists(fs::symlink_status(tap_link))) << "no symlink is left behind";
  }
  EXPECT_EQ(slurp(dir + "/existing.tap"), "precious\n");
  EXPECT_EQ(peer.request_count(), 0u);
}

TEST_F(DxlTap, DamagedRecordingsAreOneLineAndNothingIsSent) {
  auto tap = start_tap();
  host_session();
  ASSERT_EQ(tap->wait(10s).exit_code, 0);
  peer.clear_requests();
  const std::string good = slurp(recording);
  const std::string cut = dir + "/cut.tap", damaged = dir + "/damaged.tap";
  std::ofstream(cut) << good.substr(0, good.size() - 40);  // inside the last record or the end line
  std::string bad = good;
  bad[good.find("\n", good.find("records\n") + 8) - 3] ^= 0x01;  // one character of the first record
  std::ofstream(damaged) << bad;
  for (const auto& file : {cut, damaged}) {
    SCOPED_TRACE(file);
    auto d = dxl({"decode", file});
    EXPECT_EQ(d.exit_code, 2);
    expect_one_error_line(d, file + ":");
    auto r = dxl({"--port", peer.slave_path(), "replay", file});
    EXPECT_EQ(r.exit_code, 2);
    expect_one_error_line(r, "nothing was replayed");
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(peer.request_count(), 0u) << "a damaged recording is never replayed";
  auto d = dxl({"decode", cut});
  EXPECT_TRUE(contains(d.out, "PING id 200")) << "the records before the damage are listed: " << d.out;
  for (const auto& [args, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"decode", dir + "/nothing-here.tap"}, "cannot open"},
           {{"decode", "/etc/hostname"}, "not a bus recording"},
           {{"decode"}, "FILE is required"}}) {
    const auto r = dxl(args);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_error_line(r, what);
  }
}

}  // namespace
