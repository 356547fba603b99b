#include "darwin/sim/bus/cm730.hpp"

#include <algorithm>
#include <chrono>
#include <numbers>

namespace darwin::sim {

namespace p = darwin::protocols;
namespace cm = darwin::protocols::cm730;

namespace {
constexpr auto kPing = static_cast<std::uint8_t>(p::Instruction::Ping);
constexpr auto kRead = static_cast<std::uint8_t>(p::Instruction::Read);
constexpr auto kWrite = static_cast<std::uint8_t>(p::Instruction::Write);
constexpr auto kReset = static_cast<std::uint8_t>(p::Instruction::Reset);
constexpr auto kSyncWrite = static_cast<std::uint8_t>(p::Instruction::SyncWrite);
constexpr std::size_t kMaxReadBytes = p::kMaxParams;  // status LENGTH = count + 2 must fit one byte
constexpr int kAdcChannels = 15;
}  // namespace

Cm730::Cm730(const Plant& plant, PowerSwitch power, const Cm730Options& options)
    : Device(p::cm730_table()), plant_(plant), power_(std::move(power)), options_(options),
      rng_(options.noise_seed) {
  boot();
}

void Cm730::boot() {
  mem_.fill(0);
  load_defaults(/*eeprom=*/true, /*ram=*/true);
  if (power_) power_(false);
  update_from_plant();
  refresh_adc();
}

bool Cm730::dxl_power() const { return mem_[cm::kDxlPower] != 0; }
std::uint16_t Cm730::head_led() const { return peek_word(cm::kLedHead); }
std::uint16_t Cm730::eye_led() const { return peek_word(cm::kLedEye); }
std::uint8_t Cm730::panel_leds() const { return mem_[cm::kLedPanel]; }
std::uint32_t Cm730::host_bps() const { return p::baud_register_to_bps(baud_register()); }

void Cm730::cut_dxl_power() {
  if (!dxl_power()) return;
  mem_[cm::kDxlPower] = 0;
  if (power_) power_(false);
}

void Cm730::power_on_at_start() {
  mem_[cm::kDxlPower] = 1;
  if (power_) power_(true);
}

void Cm730::update_from_plant() {
  mem_[cm::kButton] = plant_.buttons();
  const ImuState imu = plant_.imu();
  p::BodyVector f{imu.specific_force_mps2.x, imu.specific_force_mps2.y, imu.specific_force_mps2.z};
  p::BodyVector w{imu.angular_rate_rad_s.x, imu.angular_rate_rad_s.y, imu.angular_rate_rad_s.z};
  // A zero off 512: the same offset in counts expressed in body units, through the channel mapping of
  // protocols::body_to_cm730_counts (ACCEL_X = -y, ACCEL_Y = +x, ACCEL_Z = sign * z; GYRO_X = -x,
  // GYRO_Y = -y, GYRO_Z = +z), so that the reading is round(zero + value in counts) before the clamp.
  const auto& az = options_.accel_zero;
  const auto& gz = options_.gyro_zero;
  const double g_per_count = p::kStandardGravity / p::kAccelCountsPerG;
  const double rad_s_per_count = options_.imu.gyro.dps_per_count * std::numbers::pi / 180.0;
  f.y -= (az[0] - p::kImuCenter) * g_per_count;
  f.x += (az[1] - p::kImuCenter) * g_per_count;
  f.z += options_.imu.accel_z_sign * (az[2] - p::kImuCenter) * g_per_count;
  w.x -= (gz[0] - p::kImuCenter) * rad_s_per_count;
  w.y -= (gz[1] - p::kImuCenter) * rad_s_per_count;
  w.z += (gz[2] - p::kImuCenter) * rad_s_per_count;
  const p::Cm730ImuCounts c = p::body_to_cm730_counts(f, w, options_.imu);
  poke_word(cm::kGyroZ, c.gyro_z);
  poke_word(cm::kGyroY, c.gyro_y);
  poke_word(cm::kGyroX, c.gyro_x);
  poke_word(cm::kAccelX, c.accel_x);
  poke_word(cm::kAccelY, c.accel_y);
  poke_word(cm::kAccelZ, c.accel_z);
  mem_[cm::kVoltage] = p::volts_to_tenths(plant_.supply_voltage_v());
}

void Cm730::refresh_adc() {
  for (int k = 0; k < kAdcChannels; ++k) {
    int v = options_.adc_level;
    if (options_.adc_noise > 0) {
      const std::uint64_t span = 2u * options_.adc_noise + 1u;
      v += static_cast<int>(rng_() % span) - options_.adc_noise;
    }
    poke_word(static_cast<std::uint8_t>(cm::kAdcFirst + 2 * k),
              static_cast<std::uint16_t>(std::clamp(v, 0, p::kImuMaxCount)));
  }
}

std::uint8_t Cm730::write(std::uint8_t address, std::span<const std::uint8_t> data) {
  if (const std::uint8_t err = validate_write(address, data, WordRule::WholeWords, false)) return err;
  const bool power_before = dxl_power();
  std::copy(data.begin(), data.end(), mem_.begin() + address);
  if (dxl_power() != power_before && power_) power_(dxl_power());
  return 0;
}

void Cm730::read(std::uint8_t address, std::uint8_t length, StatusReply& reply) {
  if (options_.adc_noise > 0) refresh_adc();
  read_memory(address, static_cast<std::uint8_t>(std::min<std::size_t>(length, kMaxReadBytes)), reply.data);
}

bool Cm730::handle(const InstructionPacket& packet, StatusReply& reply) {
  const bool bc = packet.broadcast();
  const std::uint8_t instr = packet.instruction;
  const auto frame = packet.frame();
  std::uint8_t err = 0;
  switch (instr) {
    case kPing:
      if (bc) reply.extra_delay = std::chrono::milliseconds(id());  // "for avoiding data crush"
      break;
    case kRead: {
      const auto req = p::parse_read(frame);
      if (req)
        read(req->address, req->length, reply);
      else
        err = p::error_bit::kInstruction;
      break;
    }
    case kWrite: {
      const auto req = p::parse_write(frame);
      err = req ? write(req->address, req->data) : p::error_bit::kInstruction;
      break;
    }
    case kSyncWrite: {
      const auto req = p::parse_sync_write(frame);
      if (!req) {
        err = p::error_bit::kInstruction;
        break;
      }
      const auto slice = req->slice_for(id());
      if (!slice) return false;
      err = write(req->address, *slice);
      break;
    }
    case kReset:
    case kInstDigitalReset: {
      const bool allowed = status_allowed(instr, bc, return_level());
      reply.id = id();
      boot();
      return allowed;
    }
    default:  // REG_WRITE, ACTION and anything unknown
      err = p::error_bit::kInstruction;
      break;
  }
  if (!status_allowed(instr, bc, return_level())) {
    reply.clear();
    return false;
  }
  reply.error = err;
  return true;
}

bool Cm730::handle_corrupt(const InstructionPacket& packet, StatusReply& reply) {
  if (packet.instruction == kPing) return false;
  if (!status_allowed(packet.instruction, packet.broadcast(), return_level())) return false;
  reply.error = p::error_bit::kChecksum;
  return true;
}

bool Cm730::bulk_read(std::uint8_t address, std::uint8_t length, StatusReply& reply) {
  if (return_level() < 1) return false;
  read(address, length, reply);
  return true;
}

}  // namespace darwin::sim
