#pragma once
// Test helper: a scripted Dynamixel "bus" behind a real pseudo-terminal.
//
// ScriptedPeer opens a pty master (posix_openpt / grantpt / unlockpt, raw mode), exposes the slave
// path for the code under test (SerialLink, the dxl binary) and answers instruction packets from a
// thread. By default it behaves like the devices added with add_device() (PING, READ, WRITE,
// REG_WRITE, ACTION, RESET, SYNC_WRITE, chained BULK_READ, broadcast = no reply). A Script callback
// sees every request together with that default answer and decides what really goes back: the
// default, nothing (silence), a corrupted copy, garbage first, chunks with gaps, a delay, or anything.
//
// The peer keeps its own slave fd open so the pty survives clients opening and closing it; vanish()
// closes everything, so a connected client sees the device disappear.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"

namespace darwin::hil::test {

using protocols::Bytes;

struct Response {
  Bytes bytes;                             // sent as is (may hold several packets, garbage...)
  std::chrono::microseconds delay{0};      // before the first byte
  std::size_t chunk_size = 0;              // 0: one write
  std::chrono::microseconds chunk_gap{0};  // pause between chunks
};

// A status packet, encoded by protocols.
Bytes status_packet(std::uint8_t id, std::uint8_t error, std::span<const std::uint8_t> data = {});
// The same bytes with the last byte (checksum) inverted.
Bytes with_bad_checksum(Bytes packet);
// `garbage` followed by `packet`.
Bytes with_garbage_prefix(Bytes packet, Bytes garbage = {0x00, 0xFF, 0x13, 0xFF, 0xFF, 0xFF});
// A control table image (length bytes) with the table's defaults and ID / model number filled in.
std::vector<std::uint8_t> default_table(const protocols::ControlTable& table, std::uint8_t id);

class ScriptedPeer {
 public:
  // `default_reply` is what the emulated devices would send (nullopt: they would stay silent).
  // Return what to send instead (nullopt: silence). Runs on the peer thread.
  using Script = std::function<std::optional<Response>(const protocols::Frame& request,
                                                       std::optional<Response> default_reply)>;

  ScriptedPeer();
  ~ScriptedPeer();
  ScriptedPeer(const ScriptedPeer&) = delete;
  ScriptedPeer& operator=(const ScriptedPeer&) = delete;

  bool ok() const { return master_fd_ >= 0; }
  const std::string& error() const { return error_; }
  const std::string& slave_path() const { return slave_path_; }

  // Emulated device: `table` is the control table image (address = index).
  void add_device(std::uint8_t id, std::vector<std::uint8_t> table);
  void add_mx28(std::uint8_t id);   // MX-28 defaults
  void add_cm730();                 // CM730 at ID 200
  void remove_device(std::uint8_t id);
  std::vector<std::uint8_t> table(std::uint8_t id) const;
  void poke(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> bytes);

  void set_script(Script script);

  // Raw instruction packets received so far (complete, checksum-verified ones).
  std::vector<Bytes> requests() const;
  std::size_t request_count() const;
  bool wait_for_requests(std::size_t n, std::chrono::milliseconds timeout) const;
  void clear_requests();

  // Unsolicited bytes towards the client.
  void send_raw(const Bytes& bytes);

  // The device disappears: closes the master and the peer's own slave fd.
  void vanish();

 private:
  void run();
  std::optional<Response> default_reply(const protocols::Frame& frame);
  void send(const Response& r);

  int master_fd_ = -1;
  int slave_keepalive_fd_ = -1;
  std::string slave_path_;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;

  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::map<std::uint8_t, std::vector<std::uint8_t>> devices_;
  Script script_;
  std::vector<Bytes> requests_;
  std::mutex write_mutex_;
};

}  // namespace darwin::hil::test
