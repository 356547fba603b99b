#include "darwin/sim/bus/bus.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace darwin::sim {

namespace p = darwin::protocols;

namespace {
constexpr auto kBulkRead = static_cast<std::uint8_t>(p::Instruction::BulkRead);
constexpr double kTimeEpsilon = 1e-9;

// Would a receiver on the wire accept these bytes as a status packet from `id`?
bool intact_packet(std::span<const std::uint8_t> b, std::uint8_t id) {
  if (b.size() < p::kMinPacketSize || b[0] != p::kHeaderByte || b[1] != p::kHeaderByte || b[2] != id) return false;
  if (static_cast<std::size_t>(b[3]) + 4 != b.size()) return false;
  return p::checksum(b.subspan(2, b.size() - 3)) == b.back();
}
}  // namespace

Bus::Bus(Plant& plant, BusConfig config, DarwinOptions options, FaultPlan faults)
    : plant_(plant), config_(config), faults_(std::move(faults)), rx_(config.inter_byte_timeout) {
  for (const auto& ev : faults_.plan().servo_errors)
    if (ev.id < 1 || ev.id > kServoCount)
      throw FaultConfigError("servo error event for ID " + std::to_string(ev.id) + ": no such servo (1..20)");

  cm730_ = std::make_unique<Cm730>(plant_, [this](bool on) { set_rail(on); }, options.cm730);
  devices_.push_back(cm730_.get());
  for (int i = 0; i < kServoCount; ++i) {
    servos_[i] = std::make_unique<Mx28>(i, plant_, darwin_servo_setup(static_cast<std::uint8_t>(i + 1)), options.mx28);
    devices_.push_back(servos_[i].get());
  }
  if (options.fsr) {
    fsr_[0] = std::make_unique<FsrBoard>(Foot::Right, plant_, options.fsr_firmware);
    fsr_[1] = std::make_unique<FsrBoard>(Foot::Left, plant_, options.fsr_firmware);
    devices_.push_back(fsr_[0].get());
    devices_.push_back(fsr_[1].get());
  }
  busy_until_.assign(devices_.size(), BusTime{0});
  listeners_.reserve(devices_.size());
  power_cut_done_.assign(faults_.plan().power_cuts.size(), 0);
  if (options.start.dxl_power) {
    cm730_->power_on_at_start();
    for (auto& srv : servos_) {
      if (options.start.goal) srv->start_holding(options.start.goal->at(srv->index()), options.start.torque_on);
      else if (options.start.torque_on) srv->start_holding(std::nullopt, true);
    }
  } else {
    set_rail(false);
  }
  fire_events();
}

Mx28& Bus::servo(int id) {
  if (id < 1 || id > kServoCount) throw std::out_of_range("servo id " + std::to_string(id));
  return *servos_[id - 1];
}

void Bus::set_rail(bool on) {
  plant_.set_servo_power(on);
  for (auto& s : servos_)
    if (s) s->set_powered(on);
  for (auto& f : fsr_)
    if (f) f->set_powered(on);
}

bool Bus::reachable(const Device& d) const {
  if (!d.online()) return false;
  if (!d.on_servo_rail()) return true;
  return cm730_->dxl_power() && p::baud_register_to_bps(d.baud_register()) == cm730_->host_bps();
}

Device* Bus::reachable_device(std::uint8_t id) {
  for (Device* d : devices_)
    if (d->id() == id && reachable(*d)) return d;
  return nullptr;
}

std::size_t Bus::index_of(const Device* d) const {
  return static_cast<std::size_t>(std::find(devices_.begin(), devices_.end(), d) - devices_.begin());
}

void Bus::receive(std::span<const std::uint8_t> bytes, BusTime now, BusOutput& out) {
  stats_.bytes_in += bytes.size();
  for (const std::uint8_t b : bytes)
    if (rx_.push(b, now)) dispatch(rx_.packet(), now, out);
}

void Bus::advance(double dt_s) {
  if (!(dt_s > 0)) return;
  plant_.advance(dt_s);
  ++stats_.plant_steps;
  cm730_->update_from_plant();
  for (auto& s : servos_) s->update_from_plant();
  for (auto& f : fsr_)
    if (f) f->update_from_plant();
  fire_events();
}

void Bus::fire_events() {
  const double now = plant_.time_s() + kTimeEpsilon;
  const auto& plan = faults_.plan();
  if (!plan.servo_errors.empty()) {
    std::array<std::uint8_t, kServoCount> bits{};
    for (const auto& ev : plan.servo_errors) {
      const bool started = now >= ev.at_s;
      const bool ended = ev.duration_s && now >= ev.at_s + *ev.duration_s;
      if (started && !ended) bits[ev.id - 1] |= ev.bits;
    }
    for (int i = 0; i < kServoCount; ++i)
      if (servos_[i]->injected_errors() != bits[i]) servos_[i]->set_injected_errors(bits[i]);
  }
  for (std::size_t i = 0; i < plan.power_cuts.size(); ++i) {
    if (power_cut_done_[i] || now < plan.power_cuts[i].at_s) continue;
    power_cut_done_[i] = 1;
    cm730_->cut_dxl_power();
  }
}

void Bus::dispatch(const InstructionPacket& packet, BusTime t, BusOutput& out) {
  if (packet.checksum_ok)
    ++stats_.packets;
  else
    ++stats_.corrupt_packets;
  if (observer_) observer_(packet);

  if (packet.checksum_ok && packet.instruction == kBulkRead) {
    run_bulk_read(packet, t, out);
    return;
  }
  // Who hears it is fixed before anything executes.
  listeners_.clear();
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    const Device& d = *devices_[i];
    if ((packet.broadcast() || packet.id == d.id()) && reachable(d)) listeners_.push_back(i);
  }
  if (listeners_.empty()) {
    ++stats_.ignored_packets;
    return;
  }
  for (const std::size_t i : listeners_) {
    reply_.clear();
    Device& d = *devices_[i];
    const bool answer = packet.checksum_ok ? d.handle(packet, reply_) : d.handle_corrupt(packet, reply_);
    if (answer) emit(i, reply_, t, out);
  }
}

void Bus::run_bulk_read(const InstructionPacket& packet, BusTime t, BusOutput& out) {
  ++stats_.bulk_reads;
  if (config_.lockstep_period_s) advance(*config_.lockstep_period_s);
  if (!p::parse_bulk_read(packet.frame(), entries_)) return;
  BusTime prev_end = t;
  bool chain = true;
  for (const auto& e : entries_) {
    std::size_t index = devices_.size();
    if (chain) {
      for (std::size_t i = 0; i < devices_.size(); ++i) {
        const Device& d = *devices_[i];
        if (d.id() == e.id && (packet.broadcast() || packet.id == d.id()) && reachable(d)) {
          index = i;
          break;
        }
      }
    }
    if (!chain || index == devices_.size()) {
      chain = false;
      ++stats_.bulk_silenced;
      continue;
    }
    reply_.clear();
    if (!devices_[index]->bulk_read(e.address, e.length, reply_)) {
      chain = false;
      ++stats_.bulk_silenced;
      continue;
    }
    const EmitResult r = emit(index, reply_, prev_end, out);
    if (!r.intact) {
      chain = false;  // the next device never sees its predecessor's packet
      continue;
    }
    prev_end = r.end;
  }
}

Bus::EmitResult Bus::emit(std::size_t device_index, const StatusReply& reply, BusTime earliest, BusOutput& out) {
  Device& d = *devices_[device_index];
  const std::uint8_t id = reply.id.value_or(d.id());
  if (faults_.drop(id)) {
    ++stats_.dropped_replies;
    return {false, earliest};
  }
  const std::size_t offset = out.bytes_.size();
  if (p::encode_status(out.bytes_, id, reply.error, reply.data) != p::EncodeStatus::Ok) {
    out.bytes_.resize(offset);
    return {false, earliest};
  }
  const std::size_t size = out.bytes_.size() - offset;
  const auto bytes = std::span<std::uint8_t>(out.bytes_).subspan(offset, size);
  const std::size_t flipped = faults_.corrupt(id, bytes);
  if (flipped) ++stats_.corrupted_replies;

  const BusTime injected = faults_.delay(id);
  BusTime start = std::max({earliest, busy_until_[device_index], bus_free_});
  if (config_.wire_timing) start += d.return_delay();
  start += reply.extra_delay + injected;
  BusTime duration{0};
  if (config_.wire_timing) {
    const double seconds = static_cast<double>(size) * config_.bits_per_byte / static_cast<double>(host_bps());
    duration = BusTime(static_cast<std::int64_t>(std::llround(seconds * 1e9)));
  }
  const BusTime end = start + duration;
  busy_until_[device_index] = end;
  // A reply parked in the future (broadcast-PING wait, injected delay) does not hold up the others.
  if (reply.extra_delay.count() == 0 && injected.count() == 0) bus_free_ = std::max(bus_free_, end);
  out.packets_.push_back(Transmission{start, end, id, offset, size, flipped});
  ++stats_.replies;
  return {flipped == 0 || intact_packet(bytes, id), end};
}

}  // namespace darwin::sim
