// Fault plan parsing: YAML file and CLI specs, with one clear error line each.
#include <gtest/gtest.h>

#include <fstream>

#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/faults.hpp"

namespace darwin::sim {
namespace {

namespace eb = protocols::error_bit;

TEST(FaultYaml, FullExample) {
  const auto plan = parse_fault_yaml(R"(
seed: 42
all:
  drop: 0.01
  bit_error_rate: 1e-5
  delay_ms: 0.5
devices:
  - {id: 7, drop: 1.0}
  - {id: 200, delay_ms: 2}
events:
  - {at: 2.5, servo: 7, error: overload}
  - {at: 3.0, servo: 9, error: [overheat, voltage], duration: 1.5}
  - {at: 5.0, power_cut: true}
)");
  EXPECT_EQ(plan.seed, 42u);
  EXPECT_DOUBLE_EQ(plan.all.drop, 0.01);
  EXPECT_DOUBLE_EQ(plan.all.bit_error_rate, 1e-5);
  EXPECT_EQ(plan.all.delay, std::chrono::microseconds(500));
  ASSERT_EQ(plan.devices.size(), 2u);
  EXPECT_DOUBLE_EQ(plan.devices.at(7).drop, 1.0);
  EXPECT_EQ(plan.devices.at(200).delay, std::chrono::milliseconds(2));
  ASSERT_EQ(plan.servo_errors.size(), 2u);
  EXPECT_EQ(plan.servo_errors[0].bits, eb::kOverload);
  EXPECT_FALSE(plan.servo_errors[0].duration_s);
  EXPECT_EQ(plan.servo_errors[1].bits, eb::kOverheating | eb::kInputVoltage);
  EXPECT_DOUBLE_EQ(*plan.servo_errors[1].duration_s, 1.5);
  ASSERT_EQ(plan.power_cuts.size(), 1u);
  EXPECT_DOUBLE_EQ(plan.power_cuts[0].at_s, 5.0);
}

std::string error_of(const std::string& yaml) {
  try {
    parse_fault_yaml(yaml, "f.yaml");
  } catch (const FaultConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultYaml, ErrorsNameTheLineAndTheProblem) {
  EXPECT_EQ(error_of("seed: 1\nall:\n  dorp: 0.1\n"),
            "f.yaml:3: unknown key 'dorp' in 'all' (expected drop, bit_error_rate, delay_ms)");
  EXPECT_EQ(error_of("all: {drop: 1.5}\n"), "f.yaml:1: 'drop' = 1.5 is out of range [0, 1]");
  EXPECT_EQ(error_of("all: {drop: lots}\n"), "f.yaml:1: 'drop' must be a number");
  EXPECT_EQ(error_of("devices:\n  - {id: 300, drop: 1}\n"), "f.yaml:2: 'id' must be 0..253");
  EXPECT_EQ(error_of("events:\n  - {at: 1, servo: 3, error: melted}\n"),
            "f.yaml:2: unknown servo error 'melted' (expected voltage, overheat, overload or a bit mask)");
  EXPECT_EQ(error_of("events:\n  - {servo: 3, error: overload}\n"),
            "f.yaml:2: each event needs 'at' (seconds of simulated time)");
  EXPECT_EQ(error_of("bogus: 1\n"),
            "f.yaml:1: unknown key 'bogus' in the faults file (expected seed, all, devices, events)");
  EXPECT_NE(error_of("all: [1, 2\n").find("f.yaml:"), std::string::npos);  // syntax error
  EXPECT_EQ(error_of("seed: -3\n"), "f.yaml:1: 'seed' must be a non-negative integer");
  EXPECT_EQ(error_of("events:\n  - {at: 1, power_cut: maybe}\n"), "f.yaml:2: 'power_cut' must be true");
  EXPECT_EQ(error_of(""), "");  // empty file: no faults
}

TEST(FaultYaml, MissingFile) {
  EXPECT_THROW(load_fault_file("/nonexistent/faults.yaml"), FaultConfigError);
  const std::string path = ::testing::TempDir() + "faults_ok.yaml";
  std::ofstream(path) << "seed: 5\n";
  EXPECT_EQ(load_fault_file(path).seed, 5u);
}

TEST(FaultSpecs, CliParsers) {
  EXPECT_EQ(parse_error_bits("overload"), eb::kOverload);
  EXPECT_EQ(parse_error_bits("overheat, voltage"), eb::kOverheating | eb::kInputVoltage);
  EXPECT_EQ(parse_error_bits("0x24"), eb::kOverheating | eb::kOverload);
  EXPECT_THROW(parse_error_bits("0x08"), FaultConfigError);
  EXPECT_THROW(parse_error_bits(""), FaultConfigError);
  const auto [id, v] = parse_id_value("7=0.5", "--drop-id");
  EXPECT_EQ(id, 7);
  EXPECT_DOUBLE_EQ(v, 0.5);
  EXPECT_THROW(parse_id_value("7:0.5", "--drop-id"), FaultConfigError);
  EXPECT_THROW(parse_id_value("254=1", "--drop-id"), FaultConfigError);
  const auto ev = parse_servo_error("7:overload,overheat@2.5+1");
  EXPECT_EQ(ev.id, 7);
  EXPECT_EQ(ev.bits, eb::kOverload | eb::kOverheating);
  EXPECT_DOUBLE_EQ(ev.at_s, 2.5);
  EXPECT_DOUBLE_EQ(*ev.duration_s, 1.0);
  EXPECT_FALSE(parse_servo_error("3:voltage@0").duration_s);
  EXPECT_THROW(parse_servo_error("7@2.5"), FaultConfigError);
  EXPECT_THROW(parse_servo_error("7:overload@-1"), FaultConfigError);
  EXPECT_THROW(parse_servo_error("7:overload@1+0"), FaultConfigError);
}

TEST(FaultInjectorTest, SeedDeterminesDraws) {
  FaultPlan p;
  p.seed = 9;
  p.all.drop = 0.5;
  FaultInjector a(p), b(p);
  p.seed = 10;
  FaultInjector c(p);
  int same = 0, differ = 0;
  for (int i = 0; i < 200; ++i) {
    const bool x = a.drop(1), y = b.drop(1), z = c.drop(1);
    EXPECT_EQ(x, y);
    (x == z ? same : differ)++;
  }
  EXPECT_GT(differ, 0);
  FaultInjector idle;
  EXPECT_FALSE(idle.active());
  EXPECT_FALSE(idle.drop(1));
}

TEST(FaultInjectorTest, PerDeviceCombinesWithGlobal) {
  FaultPlan p;
  p.all.delay = std::chrono::milliseconds(1);
  p.device(5).delay = std::chrono::milliseconds(2);
  p.device(5).drop = 1.0;
  FaultInjector f(p);
  EXPECT_EQ(f.delay(5), std::chrono::milliseconds(3));
  EXPECT_EQ(f.delay(6), std::chrono::milliseconds(1));
  EXPECT_TRUE(f.drop(5));
  EXPECT_FALSE(f.drop(6));
}

}  // namespace
}  // namespace darwin::sim
