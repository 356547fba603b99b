// dxl imu-calibrate: the bus side of the IMU calibration (hil/README.md, "dxl imu-calibrate"). Reads
// the CM730's GYRO_Z..ACCEL_Z (38..49) with a one-entry BULK_READ at a steady rate, hands the samples
// to imu::calibrate (imu_calibration.cpp) with the prompts, and writes the result.
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"
#include "dxl_tool.hpp"
#include "imu_calibration.hpp"

namespace dxl_tool {

namespace hil = darwin::hil;
namespace proto = darwin::protocols;
namespace cm = darwin::protocols::cm730;

namespace {

constexpr int kMaxConsecutiveFailures = 10;

// One BULK_READ of ID 200 @38, 12 bytes, per sample. Realtime: paced by absolute deadlines, each
// sample stamped with the monotonic clock when its reply is in. Lockstep (darwin-sim --clock
// lockstep, whose time advances one period per BULK_READ): sample k is at k * period.
class BusSource final : public imu::SampleSource {
 public:
  BusSource(hil::BusMaster& bus, bool lockstep, double period_s, std::vector<imu::Sample>* record)
      : bus_(bus), lockstep_(lockstep), period_(period_s), record_(record) {
    const proto::BulkReadEntry entry{cm::kId, cm::kGyroZ, 12};
    plan_.set_entries(std::span<const proto::BulkReadEntry>(&entry, 1));
    start_ = next_ = std::chrono::steady_clock::now();
  }

  imu::Sample next() override {
    int failures = 0;
    std::string last;
    while (true) {
      if (!lockstep_ && requests_ > 0) {
        next_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_));
        sleep_until(next_);
      }
      if (g_stop) throw Failure{kInterrupted, "interrupted"};
      const hil::TxResult r = bus_.bulk_read(plan_);
      const double t = lockstep_ ? static_cast<double>(requests_) * period_
                                 : std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      ++requests_;
      if (r.status == hil::TxStatus::LinkError) throw Failure{kPort, r.message()};
      if (plan_.entry(0).answered()) {
        const auto d = plan_.data(0);
        auto word = [&](std::uint8_t address) { return static_cast<int>(proto::read_word(&d[address - cm::kGyroZ])); };
        imu::Sample s;
        s.t = t;
        s.c = {word(cm::kGyroX), word(cm::kGyroY), word(cm::kGyroZ), word(cm::kAccelX), word(cm::kAccelY), word(cm::kAccelZ)};
        if (record_) record_->push_back(s);
        return s;
      }
      last = r.message();
      if (++failures >= kMaxConsecutiveFailures)
        throw Failure{kBusFailure, "the CM730 stopped answering (" + std::to_string(failures) + " reads in a row): " + last};
    }
  }

 private:
  static void sleep_until(std::chrono::steady_clock::time_point t) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    while (!g_stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }

  hil::BusMaster& bus_;
  bool lockstep_;
  double period_;
  std::vector<imu::Sample>* record_;
  hil::BulkRead plan_;
  std::chrono::steady_clock::time_point start_, next_;
  long requests_ = 0;
};

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// The whole file or nothing: written next to it, then renamed over it.
void write_whole(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw Failure{kBusFailure, "cannot write " + tmp + ": " + std::strerror(errno)};
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Failure{kBusFailure, "cannot rename " + tmp + " to " + path + ": " + ec.message()};
  }
}

}  // namespace

int cmd_imu_calibrate(const PortSettings& port, const ImuCalibrateArgs& a, bool json, double margin_ms, int retries) {
  if (!(a.angle_deg > 0.0 && a.angle_deg <= 3600.0)) throw Failure{kUsage, "--angle-deg must be in (0, 3600]"};
  if (!(a.period_ms >= 1.0 && a.period_ms <= 100.0)) throw Failure{kUsage, "--period-ms must be 1..100"};
  if (!(a.still_s >= 0.2 && a.still_s <= 10.0)) throw Failure{kUsage, "--still-s must be 0.2..10"};
  if (!(a.timeout_s >= 1.0 && a.timeout_s <= 600.0)) throw Failure{kUsage, "--timeout-s must be 1..600"};
  for (const std::string& f : {a.out, a.samples}) {
    if (f.empty()) continue;
    const std::filesystem::path dir = std::filesystem::absolute(f).parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) throw Failure{kUsage, f + ": no directory " + dir.string()};
    if (std::filesystem::is_directory(f, ec)) throw Failure{kUsage, f + " is a directory"};
  }

  hil::SerialOptions options;
  options.baud = port.baud;
  options.fix_latency_timer = port.fix_latency;
  auto opened = hil::SerialLink::open(port.port, options);
  if (!opened.link) throw Failure{kPort, opened.status.message};
  hil::BusMasterConfig config;
  config.retries = retries;
  config.timing.margin = std::chrono::microseconds(static_cast<std::int64_t>(margin_ms * 1000.0));
  hil::BusMaster bus(*opened.link, config);

  std::uint16_t model = 0;
  const hil::TxResult r = bus.read_word(cm::kId, proto::common::kModelNumber, model);
  if (r.status == hil::TxStatus::LinkError) throw Failure{kPort, r.message()};
  if (!r.ok()) throw Failure{kBusFailure, r.message() + ": no CM730 answers at ID 200 (wrong port or baud?)"};
  if (model != cm::kModelNumber) throw Failure{kBusFailure, "ID 200 is model " + std::to_string(model) + ", not a CM730"};

  imu::Settings s;
  s.angle_deg = a.angle_deg;
  s.still_s = a.still_s;
  s.timeout_s = a.timeout_s;
  s.guided = !a.scripted;
  imu::Ui ui;
  ui.say = [json](const std::string& line) {
    if (!json) std::cout << line << '\n' << std::flush;
  };
  ui.ask = [json](const std::string& prompt) {
    std::ostream& o = json ? std::cerr : std::cout;
    o << prompt << ": " << std::flush;
    std::string line;
    if (!std::getline(std::cin, line)) {
      if (g_stop) throw Failure{kInterrupted, "interrupted"};
      return false;
    }
    return true;
  };
  if (!json)
    std::cout << "dxl imu-calibrate: CM730 on " << port.port << ", " << (a.scripted ? "scripted" : "guided") << ", turns of "
              << a.angle_deg << " deg, " << a.period_ms << " ms per sample" << (a.lockstep ? " (lockstep)" : "") << '\n'
              << std::flush;

  std::vector<imu::Sample> samples;
  BusSource source(bus, a.lockstep, a.period_ms / 1000.0, a.samples.empty() ? nullptr : &samples);
  auto write_samples = [&] {
    if (a.samples.empty()) return;
    std::string csv = "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n";
    char line[96];
    for (const auto& x : samples) {
      std::snprintf(line, sizeof line, "%.4f,%d,%d,%d,%d,%d,%d\n", x.t, x.c[0], x.c[1], x.c[2], x.c[3], x.c[4], x.c[5]);
      csv += line;
    }
    write_whole(a.samples, csv);
  };
  imu::Result result;
  try {
    result = imu::calibrate(source, s, ui);
  } catch (const Failure&) {
    try {
      write_samples();  // what was read up to the failure, to look at
    } catch (const Failure&) {
    }
    throw;
  }
  write_samples();
  char rate[96];
  std::snprintf(rate, sizeof rate, "%zu samples, %.2f ms apart, turns of %g deg", result.samples,
                1000.0 * result.sample_period_s, a.angle_deg);
  const std::string yaml = imu::result_yaml(result, "dxl imu-calibrate, CM730 on " + port.port + ", " + utc_now() + ", " + rate);
  if (!a.out.empty()) write_whole(a.out, yaml);
  if (json) {
    std::cout << imu::result_json(result, a.out) << '\n';
  } else {
    std::cout << imu::result_text(result);
    if (a.out.empty()) std::cout << yaml;
    else std::cout << "wrote " << a.out << '\n';
  }
  return kOk;
}

}  // namespace dxl_tool
