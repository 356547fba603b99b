#pragma once
// Bus: the whole emulated DARwIn-OP Dynamixel bus as a pure byte-in / byte-out engine with explicit time.
// Host bytes go in with the time they arrived; status packets come out with the time at which their
// last byte reaches the host. No I/O, no threads, no clocks: the caller (darwin-sim, or a unit test)
// owns time. Reference: dynamixel-cm730-mx28.md §1.4-§2.3.
//
//  * Devices: CM730 (ID 200), 20 MX-28 (IDs 1..20, DARwIn set-up), optional FSR boards 111 / 112.
//  * The CM730 hears everything from the host; the servo-rail devices hear it only while DXL_POWER is on
//    and their baud register matches the CM730's (a servo reset to its factory 57,600 bps drops off).
//    Who hears a packet is decided when it completes, before it executes (a broadcast that switches the
//    rail on is not seen by the servos it powers).
//  * Packets for IDs nobody has are ignored. Several devices with one ID all answer (a real bus would
//    garble them).
//  * BULK_READ: strictly in list order; an entry answers only if every entry before it answered with a
//    packet that arrived intact on the wire (a device that is absent, unpowered, dropped by fault
//    injection or whose reply was corrupted silences everyone after it). First entry of a duplicated ID
//    only. With the lockstep clock the plant advances one period before the BULK_READ is answered.
//  * Timing: without wire timing every reply is due when the request completed (plus the CM730's
//    broadcast-PING wait and injected delays). With wire timing a reply starts after the bus is free
//    and the device's return delay (2 us units), and lasts bytes * bits_per_byte / baud (CM730 BAUD_RATE).
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/cm730.hpp"
#include "darwin/sim/bus/device.hpp"
#include "darwin/sim/bus/faults.hpp"
#include "darwin/sim/bus/fsr.hpp"
#include "darwin/sim/bus/mx28.hpp"
#include "darwin/sim/bus/receiver.hpp"
#include "darwin/sim/plant.hpp"

namespace darwin::sim {

struct BusConfig {
  BusTime inter_byte_timeout = std::chrono::milliseconds(100);
  bool wire_timing = false;
  double bits_per_byte = 10.0;                 // 8N1
  std::optional<double> lockstep_period_s;     // set: advance the plant by this before each BULK_READ
};

// How the robot is found when the simulation starts. Default: as a real CM730 boots (rail off). A
// plant scenario may instead start standing (ODE: servo_power / torque_on), as if a host had already
// written DXL_POWER = 1 and the goal positions.
struct StartState {
  bool dxl_power = false;
  bool torque_on = false;                                      // needs dxl_power
  std::optional<std::array<std::uint16_t, kServoCount>> goal;  // counts; default: present position
};

struct DarwinOptions {
  bool fsr = false;  // FSR boards 111 / 112 present
  Cm730Options cm730;
  Mx28Options mx28;
  DxlOptions fsr_firmware;
  StartState start;
};

// One status packet leaving the bus.
struct Transmission {
  BusTime start{0};  // first byte on the wire
  BusTime at{0};     // last byte at the host: when to hand the bytes over
  std::uint8_t id = 0;
  std::size_t offset = 0, size = 0;  // into BusOutput::bytes()
  std::size_t flipped_bits = 0;      // fault injection
};

class BusOutput {
 public:
  void clear() {
    bytes_.clear();
    packets_.clear();
  }
  bool empty() const { return packets_.empty(); }
  std::span<const Transmission> packets() const { return packets_; }
  std::span<const std::uint8_t> bytes() const { return bytes_; }  // every packet, in emission order
  std::span<const std::uint8_t> bytes(const Transmission& t) const {
    return std::span<const std::uint8_t>(bytes_).subspan(t.offset, t.size);
  }

 private:
  friend class Bus;
  protocols::Bytes bytes_;
  std::vector<Transmission> packets_;
};

struct BusStats {
  std::uint64_t bytes_in = 0;
  std::uint64_t packets = 0;           // complete packets, good checksum
  std::uint64_t corrupt_packets = 0;   // complete packets, bad checksum
  std::uint64_t ignored_packets = 0;   // addressed to nobody who could hear it
  std::uint64_t replies = 0;           // status packets sent
  std::uint64_t dropped_replies = 0;   // suppressed by fault injection
  std::uint64_t corrupted_replies = 0; // at least one bit flipped by fault injection
  std::uint64_t bulk_reads = 0;
  std::uint64_t bulk_silenced = 0;     // entries that stayed silent
  std::uint64_t plant_steps = 0;
};

class Bus {
 public:
  Bus(Plant& plant, BusConfig config = {}, DarwinOptions options = {}, FaultPlan faults = {});
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Host bytes that arrived at `now`. Replies are appended to `out` (not cleared here).
  void receive(std::span<const std::uint8_t> bytes, BusTime now, BusOutput& out);
  // Drops a partial packet older than the inter-byte timeout (receive() does it too). True if dropped.
  bool poll(BusTime now) { return rx_.abandon_if_stale(now); }
  // Advances the plant by dt, refreshes every device from it and fires due timed faults.
  void advance(double dt_s);
  double sim_time_s() const { return plant_.time_s(); }

  Cm730& cm730() { return *cm730_; }
  Mx28& servo(int id);  // by physical servo 1..20 (its ID at start-up)
  FsrBoard* fsr(Foot foot) { return fsr_[static_cast<int>(foot)].get(); }
  // Devices currently able to answer to `id` (online, powered, baud matching).
  Device* reachable_device(std::uint8_t id);
  std::span<Device* const> devices() const { return devices_; }
  Plant& plant() { return plant_; }

  std::uint32_t host_bps() const { return cm730_->host_bps(); }
  const BusConfig& config() const { return config_; }
  const BusStats& stats() const { return stats_; }
  const ReceiverStats& receiver_stats() const { return rx_.stats(); }
  const FaultInjector& faults() const { return faults_; }

  // Observer for every complete packet (diagnostics, --verbose).
  void set_packet_observer(std::function<void(const InstructionPacket&)> observer) { observer_ = std::move(observer); }

 private:
  struct EmitResult {
    bool intact = false;  // arrived on the wire as a valid packet from its sender
    BusTime end{0};
  };
  bool reachable(const Device& d) const;
  void set_rail(bool on);
  void dispatch(const InstructionPacket& packet, BusTime t, BusOutput& out);
  void run_bulk_read(const InstructionPacket& packet, BusTime t, BusOutput& out);
  EmitResult emit(std::size_t device_index, const StatusReply& reply, BusTime earliest, BusOutput& out);
  void fire_events();
  std::size_t index_of(const Device* d) const;

  Plant& plant_;
  BusConfig config_;
  FaultInjector faults_;
  FirmwareReceiver rx_;
  std::unique_ptr<Cm730> cm730_;
  std::array<std::unique_ptr<Mx28>, kServoCount> servos_;
  std::array<std::unique_ptr<FsrBoard>, 2> fsr_;
  std::vector<Device*> devices_;
  std::vector<BusTime> busy_until_;
  BusTime bus_free_{0};
  std::vector<std::size_t> listeners_;
  std::vector<protocols::BulkReadEntry> entries_;
  StatusReply reply_;
  std::vector<std::uint8_t> power_cut_done_;
  BusStats stats_;
  std::function<void(const InstructionPacket&)> observer_;
};

}  // namespace darwin::sim
