#pragma once
// The bus tap behind `dxl tap`: sits between a host program and the robot (a CM730, or darwin-sim),
// forwards every chunk of bytes the moment it is read, then records it (bus_recording.hpp). Each
// direction's bytes also go through a StreamParser, for the packet counts of the summary.
#include <csignal>
#include <cstdint>
#include <string>

#include "darwin/hil/bus_recording.hpp"
#include "darwin/hil/byte_link.hpp"
#include "darwin/hil/pty_offer.hpp"

namespace darwin::hil {

struct TapSide {
  ByteLink* link = nullptr;         // reads and writes
  int poll_fd = -1;                 // the descriptor behind `link`, to wait on both sides at once
  const PtyOffer* offer = nullptr;  // set when this side is a pty we offer: wait for its client to open
                                    // it; the client closing it is this side hanging up
};

struct TapCounts {
  std::uint64_t bytes = 0, chunks = 0, packets = 0, undecodable_bytes = 0;
};

enum class TapEnding : std::uint8_t { Interrupted, HostHungUp, RobotHungUp, RecordingFailed, LinkFailed };

struct TapResult {
  TapEnding ending = TapEnding::Interrupted;
  std::string message;  // one line: which side hung up and how, or what failed
  TapCounts host_to_robot, robot_to_host;
  std::int64_t end_ns = 0;  // last time on the recording's clock (since its start)
};

// Runs until `stop` is non-zero (set by a signal handler), a side hangs up, or a link or the recording
// fails. `start_ns` is the recording's start_monotonic_ns. Does not write the recording's end line.
TapResult run_tap(const TapSide& host, const TapSide& robot, RecordingWriter& recording, std::int64_t start_ns,
                  const volatile std::sig_atomic_t& stop);

}  // namespace darwin::hil
