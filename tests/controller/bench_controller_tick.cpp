// One whole controller tick as darwin-walk runs it, without the wire: pattern generator (planner
// update, ZMP reference over the preview horizon, preview control on both axes, swing foot, leg IK
// for both legs), servo compliance compensation, then DxlRobot::write (SYNC_WRITE encode) and
// DxlRobot::read (BULK_READ request encode, 21 replies parsed and decoded to SI) through the real
// BusMaster over an in-memory link that answers like the bus. Target: median under 20 us.
#include <benchmark/benchmark.h>

#include <deque>
#include <vector>

#include "darwin/controller/compliance.hpp"
#include "darwin/controller/io/dxl_robot.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"
#include "darwin/hil/bus_master.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/stream_parser.hpp"

namespace {

using namespace darwin;
namespace p = darwin::protocols;

// Answers READ/WRITE with a plain status, BULK_READ with one status per entry, PING of the FSR IDs
// with silence (no FSR feet). Present positions read back as the centre.
class LoopbackBus final : public hil::ByteLink {
 public:
  hil::LinkResult write_all(std::span<const std::uint8_t> bytes, std::chrono::microseconds) override {
    parser_.feed(bytes);
    for (auto ev = parser_.next(); ev.kind != p::ParseEvent::Kind::NeedMore; ev = parser_.next()) {
      if (ev.kind != p::ParseEvent::Kind::Frame) continue;
      const auto& f = ev.frame;
      reply_.clear();
      if (f.code == static_cast<std::uint8_t>(p::Instruction::BulkRead)) {
        p::parse_bulk_read(f, entries_);
        for (const auto& e : entries_) {
          data_.assign(e.length, 0);
          if (e.id != p::cm730::kId) p::write_word(data_.data(), 2048);
          p::encode_status(reply_, e.id, 0, data_);
        }
      } else if (auto r = p::parse_read(f); r && f.id != p::kBroadcastId) {
        data_.assign(r->length, 0);
        p::encode_status(reply_, f.id, 0, data_);
      } else if (f.code == static_cast<std::uint8_t>(p::Instruction::Write) && f.id != p::kBroadcastId) {
        p::encode_status(reply_, f.id, 0);
      }
      pending_.insert(pending_.end(), reply_.begin(), reply_.end());
    }
    return hil::LinkResult::success(bytes.size());
  }
  hil::LinkResult read_some(std::span<std::uint8_t> buffer, std::chrono::microseconds) override {
    const std::size_t n = std::min(buffer.size(), pending_.size());
    std::copy(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n), buffer.begin());
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return hil::LinkResult::success(n);
  }
  hil::LinkResult discard_input() override { return hil::LinkResult::success(); }
  std::uint32_t baud() const override { return 1'000'000; }
  std::string describe() const override { return "loopback"; }

 private:
  p::StreamParser parser_;
  std::vector<p::BulkReadEntry> entries_;
  p::Bytes reply_, data_;
  std::deque<std::uint8_t> pending_;
};

void BM_ControllerTickWithBusTraffic(benchmark::State& state) {
  auto generator = controller::WalkingPatternGenerator::create({});
  if (!generator) {
    state.SkipWithError(generator.error().c_str());
    return;
  }
  LoopbackBus link;
  hil::BusMasterConfig bus_config;
  bus_config.retries = 0;
  bus_config.timing.margin = std::chrono::microseconds(100);  // the absent FSR PINGs at connect()
  hil::BusMaster bus(link, bus_config);
  controller::io::DxlRobotConfig robot_config;
  robot_config.power_on_settle = std::chrono::milliseconds(0);
  // The loopback answers every READ with zeros (no model numbers, no voltage): the start-up checks,
  // which darwin-walk runs once before moving, are not what this measures.
  robot_config.checks.enabled = false;
  controller::io::DxlRobot robot(bus, robot_config);
  if (auto r = robot.connect(); !r.ok()) {
    state.SkipWithError(r.message.c_str());
    return;
  }
  controller::ComplianceParams compliance;
  controller::io::JointTargets targets;
  controller::io::RobotState sensors;
  controller::TickInput in;
  in.command = {0.1, 0.02, 0.1, true};  // walking, all three components, so every branch is busy
  generator->reset();
  for (auto _ : state) {
    const auto out = generator->tick(in);
    const auto offsets = controller::compliance_offsets(out, generator->params().leg, compliance);
    const auto legs = controller::compensated_servo_angles(out, offsets);
    for (int k = 0; k < 12; ++k) targets.position_rad[6 + k] = legs[k];
    robot.write(targets);
    robot.read(sensors);
    benchmark::DoNotOptimize(sensors.position_rad[12]);
  }
}
// Repetitions come from the command line (--benchmark_repetitions=5 --benchmark_report_aggregates_only=true):
// fixed here, they overrode the smoke run's single one, and Google Benchmark 1.7 aborted ("ComputeStats:
// Check `(run_iterations) == (run.iterations)' failed") when the slow sanitizer build's repetitions
// settled on different iteration counts.
BENCHMARK(BM_ControllerTickWithBusTraffic);

}  // namespace

BENCHMARK_MAIN();
