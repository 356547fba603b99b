// SerialLink and the line set-up, against a real pty (ScriptedPeer) and a few non-tty paths.
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <thread>

#include "darwin/hil/serial_link.hpp"
#include "scripted_peer.hpp"

namespace {

using namespace std::chrono_literals;
using darwin::hil::LineInfo;
using darwin::hil::LinkStatus;
using darwin::hil::SerialLink;
using darwin::hil::SerialOptions;
using darwin::hil::test::ScriptedPeer;

SerialOptions quiet_options() {
  SerialOptions o;
  o.diagnostics = [](std::string_view) {};
  return o;
}

TEST(SerialLink, NoSuchPortIsTyped) {
  auto r = SerialLink::open("/dev/does-not-exist-hil-test", quiet_options());
  EXPECT_EQ(r.link, nullptr);
  EXPECT_EQ(r.status.status, LinkStatus::NoSuchPort);
  EXPECT_NE(r.status.message.find("no such port"), std::string::npos) << r.status.message;
}

TEST(SerialLink, EmptyPathIsNoSuchPort) {
  auto r = SerialLink::open("", quiet_options());
  EXPECT_EQ(r.status.status, LinkStatus::NoSuchPort);
}

TEST(SerialLink, DevNullIsNotATty) {
  auto r = SerialLink::open("/dev/null", quiet_options());
  EXPECT_EQ(r.link, nullptr);
  EXPECT_EQ(r.status.status, LinkStatus::NotATty);
  EXPECT_NE(r.status.message.find("not a tty"), std::string::npos);
}

TEST(SerialLink, RegularFileAndDirectoryAreNotATty) {
  const std::string file = std::filesystem::temp_directory_path() / ("hil_not_tty_" + std::to_string(::getpid()));
  { std::ofstream(file) << "x"; }
  auto r = SerialLink::open(file, quiet_options());
  EXPECT_EQ(r.status.status, LinkStatus::NotATty);
  std::filesystem::remove(file);
  auto d = SerialLink::open("/tmp", quiet_options());
  EXPECT_EQ(d.status.status, LinkStatus::NotATty);
}

TEST(SerialLink, PermissionDeniedSuggestsDialout) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores file permissions";
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok()) << peer.error();
  ASSERT_EQ(::chmod(peer.slave_path().c_str(), 0), 0);
  auto r = SerialLink::open(peer.slave_path(), quiet_options());
  EXPECT_EQ(r.status.status, LinkStatus::PermissionDenied);
  EXPECT_NE(r.status.message.find("dialout"), std::string::npos);
}

TEST(SerialLink, OpensPtyAndToleratesUnsupportedIoctls) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok()) << peer.error();
  std::vector<std::string> warnings;
  SerialOptions o;
  o.diagnostics = [&](std::string_view w) { warnings.emplace_back(w); };
  auto r = SerialLink::open(peer.slave_path(), o);
  ASSERT_NE(r.link, nullptr) << r.status.message;
  EXPECT_TRUE(r.line.is_pty);
  EXPECT_FALSE(r.line.baud_applied);
  EXPECT_TRUE(r.link->baud_is_nominal());
  EXPECT_EQ(r.link->baud(), 1'000'000u);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_NE(r.link->describe().find("pseudo-tty"), std::string::npos);
  EXPECT_TRUE(darwin::hil::is_pseudo_terminal(r.link->native_handle()));
}

TEST(SerialLink, NonStandardBaudOnPtyIsAccepted) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  auto o = quiet_options();
  o.baud = 2'000'000 / 3;  // register value 2: not a Bxxxx constant, needs BOTHER
  auto r = SerialLink::open(peer.slave_path(), o);
  ASSERT_NE(r.link, nullptr) << r.status.message;
  EXPECT_EQ(r.link->baud(), 666'666u);
}

TEST(SerialLink, SecondOpenIsBusy) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  auto first = SerialLink::open(peer.slave_path(), quiet_options());
  ASSERT_NE(first.link, nullptr) << first.status.message;
  auto second = SerialLink::open(peer.slave_path(), quiet_options());
  EXPECT_EQ(second.link, nullptr);
  EXPECT_EQ(second.status.status, LinkStatus::Busy);
  EXPECT_NE(second.status.message.find("busy"), std::string::npos) << second.status.message;
  first.link.reset();  // closing releases it (TIOCNXCL + unlock)
  auto third = SerialLink::open(peer.slave_path(), quiet_options());
  EXPECT_NE(third.link, nullptr) << third.status.message;
}

TEST(SerialLink, ReadTimesOutWithZeroBytesWithinTheDeadline) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  auto r = SerialLink::open(peer.slave_path(), quiet_options());
  ASSERT_NE(r.link, nullptr);
  std::uint8_t buf[16];
  const auto t0 = std::chrono::steady_clock::now();
  auto res = r.link->read_some(buf, 30ms);
  const auto dt = std::chrono::steady_clock::now() - t0;
  EXPECT_TRUE(res.ok());
  EXPECT_EQ(res.bytes, 0u);
  EXPECT_GE(dt, 29ms);
  EXPECT_LT(dt, 500ms);
}

TEST(SerialLink, BytesPassBothWaysUnmodified) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  auto r = SerialLink::open(peer.slave_path(), quiet_options());
  ASSERT_NE(r.link, nullptr);
  // Raw mode: CR, LF, 0x03 (^C), 0x11 (XON) and 0xFF must pass untouched.
  const darwin::protocols::Bytes raw{0x0D, 0x0A, 0x03, 0x11, 0x13, 0xFF, 0x00, 0x7F};
  peer.send_raw(raw);
  std::vector<std::uint8_t> got;
  std::uint8_t buf[64];
  for (int i = 0; i < 20 && got.size() < raw.size(); ++i) {
    auto res = r.link->read_some(buf, 50ms);
    ASSERT_TRUE(res.ok()) << res.message;
    got.insert(got.end(), buf, buf + res.bytes);
  }
  EXPECT_EQ(got, raw);
  // The other direction: a PING arrives at the peer byte for byte.
  const darwin::protocols::Bytes ping{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
  ASSERT_TRUE(r.link->write_all(ping, 100ms).ok());
  ASSERT_TRUE(peer.wait_for_requests(1, 1s));
  EXPECT_EQ(peer.requests().at(0), ping);
}

TEST(SerialLink, DiscardInputDropsPendingBytes) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  auto r = SerialLink::open(peer.slave_path(), quiet_options());
  ASSERT_NE(r.link, nullptr);
  peer.send_raw({1, 2, 3, 4});
  std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(r.link->discard_input().ok());
  std::uint8_t buf[8];
  auto res = r.link->read_some(buf, 20ms);
  EXPECT_TRUE(res.ok());
  EXPECT_EQ(res.bytes, 0u);
}

TEST(SerialLink, VanishedPeerIsDisconnectedNotACrash) {
  auto peer = std::make_unique<ScriptedPeer>();
  ASSERT_TRUE(peer->ok());
  auto r = SerialLink::open(peer->slave_path(), quiet_options());
  ASSERT_NE(r.link, nullptr);
  peer->vanish();
  std::uint8_t buf[8];
  const auto t0 = std::chrono::steady_clock::now();
  auto res = r.link->read_some(buf, 2s);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s) << "hang-up must be reported at once";
  EXPECT_EQ(res.status, LinkStatus::Disconnected) << res.message;
  EXPECT_NE(res.message.find("vanished"), std::string::npos);
  const darwin::protocols::Bytes ping{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
  EXPECT_EQ(r.link->write_all(ping, 100ms).status, LinkStatus::Disconnected);
  EXPECT_EQ(r.link->discard_input().status, LinkStatus::Disconnected);
}

TEST(SerialLink, ConfigureSerialLineOnAPlainFdFails) {
  const int fd = ::open("/dev/null", O_RDWR);
  ASSERT_GE(fd, 0);
  auto res = darwin::hil::configure_serial_line(fd, 1'000'000, quiet_options());
  EXPECT_EQ(res.status, LinkStatus::NotATty);
  ::close(fd);
}

TEST(SerialLink, ConfigureSerialLineOnAPtyFd) {
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  const int fd = ::open(peer.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  LineInfo info;
  auto res = darwin::hil::configure_serial_line(fd, 1'000'000, quiet_options(), peer.slave_path(), &info);
  EXPECT_TRUE(res.ok()) << res.message;
  EXPECT_TRUE(info.is_pty);
  EXPECT_EQ(info.baud_method, "nominal (pty)");
  ::ioctl(fd, TIOCNXCL);
  ::close(fd);
}

TEST(FtdiLatency, ReadWriteAndAdvice) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("hil_sysfs_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root / "ttyUSB7");
  { std::ofstream(root / "ttyUSB7" / "latency_timer") << "16\n"; }
  EXPECT_EQ(darwin::hil::read_ftdi_latency_timer("ttyUSB7", root), 16);
  EXPECT_EQ(darwin::hil::read_ftdi_latency_timer("ttyUSB8", root), std::nullopt);
  std::string why;
  EXPECT_TRUE(darwin::hil::write_ftdi_latency_timer("ttyUSB7", 1, &why, root)) << why;
  EXPECT_EQ(darwin::hil::read_ftdi_latency_timer("ttyUSB7", root), 1);
  const auto advice = darwin::hil::latency_timer_advice("ttyUSB7", 16);
  EXPECT_NE(advice.find("echo 1 | sudo tee /sys/bus/usb-serial/devices/ttyUSB7/latency_timer"), std::string::npos);
  EXPECT_NE(advice.find("ATTR{latency_timer}=\"1\""), std::string::npos);
  std::filesystem::remove_all(root);
}

TEST(FtdiLatency, KernelNameFollowsSymlinks) {
  EXPECT_EQ(darwin::hil::tty_kernel_name("/dev/ttyUSB0"), "ttyUSB0");
  ScriptedPeer peer;
  ASSERT_TRUE(peer.ok());
  const std::string link = std::filesystem::temp_directory_path() / ("hil_link_" + std::to_string(::getpid()));
  std::filesystem::remove(link);
  std::filesystem::create_symlink(peer.slave_path(), link);
  EXPECT_EQ("/dev/pts/" + darwin::hil::tty_kernel_name(link), peer.slave_path());
  // The link opens like the real path.
  auto r = SerialLink::open(link, quiet_options());
  EXPECT_NE(r.link, nullptr) << r.status.message;
  std::filesystem::remove(link);
}

}  // namespace
