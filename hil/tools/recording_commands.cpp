// dxl tap / decode / replay: recording the bus between a host program and the robot, listing the
// recording, and replaying it against a robot or darwin-sim (hil/README.md, "Bus recordings").
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>

#include "darwin/hil/bus_recording.hpp"
#include "darwin/hil/bus_replay.hpp"
#include "darwin/hil/bus_tap.hpp"
#include "darwin/hil/pty_offer.hpp"
#include "darwin/hil/recorded_packets.hpp"
#include "darwin/hil/serial_link.hpp"
#include "dxl_tool.hpp"

namespace dxl_tool {

namespace hil = darwin::hil;
namespace proto = darwin::protocols;

namespace {

std::unique_ptr<hil::SerialLink> open_port(const std::string& path, const PortSettings& s) {
  hil::SerialOptions options;
  options.baud = s.baud;
  options.fix_latency_timer = s.fix_latency;
  auto opened = hil::SerialLink::open(path, options);
  if (!opened.link) throw Failure{kPort, opened.status.message};
  return std::move(opened.link);
}

const char* signal_name(int sig) { return sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "a signal"; }

std::string seconds(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) / 1e9);
  return buf;
}

void print_counts(const char* what, const hil::TapCounts& c) {
  std::printf("  %s: %llu packets, %llu bytes in %llu chunks", what, static_cast<unsigned long long>(c.packets),
              static_cast<unsigned long long>(c.bytes), static_cast<unsigned long long>(c.chunks));
  if (c.undecodable_bytes) std::printf(", %llu bytes not packets", static_cast<unsigned long long>(c.undecodable_bytes));
  std::printf("\n");
}

}  // namespace

int cmd_tap(const PortSettings& port, const TapArgs& a) {
  if (a.pty.empty() == a.host.empty()) throw Failure{kUsage, "tap needs exactly one of --pty PATH (offer a pty to the host) or --host PORT"};
  if (a.out.empty()) throw Failure{kUsage, "tap needs --out FILE (the recording)"};
  auto robot = open_port(port.port, port);
  std::unique_ptr<hil::PtyOffer> offer;
  std::unique_ptr<hil::SerialLink> host_port;
  hil::TapSide host_side, robot_side{robot.get(), robot->native_handle(), nullptr};
  std::string host_text;
  if (!a.pty.empty()) {
    auto opened = hil::PtyOffer::open(a.pty);
    if (!opened.offer) throw Failure{kPort, opened.status.message};
    offer = std::move(opened.offer);
    host_side = {&offer->link(), offer->master_fd(), offer.get()};
    host_text = "pty " + offer->link_path() + " -> " + offer->slave_path();
  } else {
    host_port = open_port(a.host, port);
    host_side = {host_port.get(), host_port->native_handle(), nullptr};
    host_text = a.host;
  }
  hil::RecordingHeader header;
  header.start_utc = hil::utc_now_text();
  header.start_monotonic_ns = hil::monotonic_ns();
  header.host = host_text;
  header.robot = port.port;
  header.baud = port.baud;
  std::string error;
  auto recording = hil::RecordingWriter::create(a.out, header, error);
  if (!recording) throw Failure{kBusFailure, error};

  std::cerr << "dxl tap: host on " << host_text << ", robot on " << robot->describe() << "; recording to " << a.out
            << " (Ctrl-C ends)\n";
  const hil::TapResult r = hil::run_tap(host_side, robot_side, *recording, header.start_monotonic_ns, g_stop);
  const std::string reason =
      r.ending == hil::TapEnding::Interrupted ? std::string("interrupted (") + signal_name(g_stop) + ")" : r.message;
  if (r.ending != hil::TapEnding::RecordingFailed && r.ending != hil::TapEnding::LinkFailed)
    std::cerr << "dxl tap: " << reason << "\n";
  std::string finish_error;
  const bool finished = r.ending == hil::TapEnding::RecordingFailed || recording->finish(r.end_ns, reason, finish_error);
  std::printf("dxl tap: %s recorded to %s, %llu records\n", seconds(r.end_ns).c_str(), a.out.c_str(),
              static_cast<unsigned long long>(recording->records()));
  print_counts("host -> robot", r.host_to_robot);
  print_counts("robot -> host", r.robot_to_host);
  std::fflush(stdout);
  if (r.ending == hil::TapEnding::RecordingFailed) throw Failure{kBusFailure, r.message};
  if (r.ending == hil::TapEnding::LinkFailed) throw Failure{kPort, r.message};
  if (!finished) throw Failure{kBusFailure, finish_error};
  return kOk;
}

int cmd_decode(const std::string& file, bool hex) {
  const hil::RecordingReadResult read = hil::read_recording(file);
  if (!read.header_ok) throw Failure{kUsage, read.error};
  const hil::Recording& rec = read.recording;
  std::printf("# %s: recorded %s, host %s, robot %s, %u baud\n", file.c_str(), rec.header.start_utc.c_str(),
              rec.header.host.c_str(), rec.header.robot.c_str(), rec.header.baud);
  std::map<std::string, std::size_t> mix;
  std::size_t status = 0, undecodable = 0;
  for (const hil::RecordedPacket& p : hil::split_packets(rec)) {
    std::string line = hil::describe_packet(p);
    if (hex && p.kind == hil::RecordedPacket::Kind::Packet) line += "  [" + proto::to_hex(p.bytes) + "]";
    std::printf("%6zu %12.6f %-6s %s\n", p.number, static_cast<double>(p.t_ns) / 1e9, hil::direction_label(p.direction),
                line.c_str());
    if (p.kind != hil::RecordedPacket::Kind::Packet) ++undecodable;
    else if (p.direction == hil::Direction::RobotToHost) ++status;
    else ++mix[hil::packet_kind_name(p)];
  }
  std::string summary;
  for (const auto& [name, n] : mix) summary += (summary.empty() ? "" : ", ") + name + " " + std::to_string(n);
  std::printf("# host> %s; robot< STATUS %zu; not packets: %zu\n", summary.empty() ? "nothing" : summary.c_str(), status,
              undecodable);
  if (read.ok()) {
    if (rec.end)
      std::printf("# end at %s: %s\n", seconds(rec.end->t_ns).c_str(), rec.end->reason.c_str());
    else
      std::printf("# no end line: the tap was stopped before it could write one (killed?)\n");
  }
  std::fflush(stdout);
  if (!read.ok())
    throw Failure{kUsage, read.error + " (the " + std::to_string(rec.records.size()) + " records before it are listed)"};
  return kOk;
}

int cmd_replay(const PortSettings& port, const ReplayArgs& a) {
  const hil::RecordingReadResult read = hil::read_recording(a.file);
  if (!read.ok()) throw Failure{kUsage, read.error + "; nothing was replayed"};
  auto link = open_port(port.port, port);
  hil::ReplayOptions options;
  options.reply_wait = std::chrono::milliseconds(a.wait_ms);
  options.listen = std::chrono::milliseconds(a.listen_ms);
  options.max_differences = static_cast<std::size_t>(a.max_differences);
  const hil::Replayer replayer(read.recording);
  const hil::ReplayReport r = replayer.run(
      *link, options,
      [&](const hil::ReplyDifference& d) {
        std::printf("%s\n", replayer.describe(d, options).c_str());
        std::fflush(stdout);
      },
      g_stop);
  std::printf("replay: %s against %s: %zu of %zu requests sent, %zu replies compared: %zu differ, %zu missing, %zu extra, "
              "%zu with bytes that are not packets%s\n",
              a.file.c_str(), port.port.c_str(), r.exchanges_sent, replayer.exchanges().size(), r.replies_compared,
              r.differing, r.missing, r.extra, r.undecodable,
              r.stopped_early ? " (stopped at --max-differences)" : "");
  std::fflush(stdout);
  if (!r.link.ok()) throw Failure{kPort, r.link.message};
  if (r.interrupted) throw Failure{kInterrupted, "interrupted"};
  if (r.differences())
    throw Failure{kBusFailure, std::to_string(r.differences()) + " replies differ from the recording"};
  return kOk;
}

}  // namespace dxl_tool
