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

// Every problem is one line: "FILE:LINE:COLUMN: 'key.path': what" (hil/yaml_config.hpp), the format of
// every YAML file of the project.
TEST(FaultYaml, ErrorsNameTheLineAndTheProblem) {
  EXPECT_EQ(error_of("seed: 1\nall:\n  dorp: 0.1\n"),
            "f.yaml:3:3: 'all.dorp': unknown key (allowed: drop, bit_error_rate, delay_ms)");
  EXPECT_EQ(error_of("all: {drop: 1.5}\n"), "f.yaml:1:13: 'all.drop': must be in [0, 1], got 1.5");
  EXPECT_EQ(error_of("all: {drop: lots}\n"), "f.yaml:1:13: 'all.drop': expected a number, got 'lots'");
  EXPECT_EQ(error_of("all: {delay_ms: .inf}\n"), "f.yaml:1:17: 'all.delay_ms': expected a finite number, got '.inf'");
  EXPECT_EQ(error_of("devices:\n  - {id: 300, drop: 1}\n"), "f.yaml:2:10: 'devices[0].id': must be in [0, 253], got 300");
  EXPECT_EQ(error_of("devices:\n  - {drop: 1}\n"), "f.yaml:2:5: 'devices[0]': missing required key 'id'");
  EXPECT_EQ(error_of("devices: {id: 7}\n"), "f.yaml:1:10: 'devices': expected a list of devices {id: N, drop: P, ...}");
  EXPECT_EQ(error_of("events:\n  - {at: 1, servo: 3, error: melted}\n"),
            "f.yaml:2:30: 'events[0].error': unknown servo error 'melted' (expected voltage, overheat, overload or a bit mask)");
  EXPECT_EQ(error_of("events:\n  - {servo: 3, error: overload}\n"), "f.yaml:2:5: 'events[0]': missing required key 'at'");
  EXPECT_EQ(error_of("events:\n  - {at: 1, servo: 25, error: overload}\n"),
            "f.yaml:2:20: 'events[0].servo': must be in [1, 20], got 25");
  EXPECT_EQ(error_of("events:\n  - {at: 1, error: overload}\n"),
            "f.yaml:2:5: 'events[0]': an event needs 'servo: ID' and 'error' (or 'power_cut: true')");
  EXPECT_EQ(error_of("bogus: 1\n"), "f.yaml:1:1: 'bogus': unknown key (allowed: seed, all, devices, events)");
  EXPECT_EQ(error_of("seed: 1\nseed: 2\n"), "f.yaml:2:1: 'seed': duplicate key");
  EXPECT_EQ(error_of("all: [1, 2\n").rfind("f.yaml:2:1: YAML syntax error: ", 0), 0u) << error_of("all: [1, 2\n");
  EXPECT_EQ(error_of("[1, 2]\n"), "f.yaml:1:1: expected a mapping (key: value)");
  EXPECT_EQ(error_of("seed: -3\n"), "f.yaml:1:7: 'seed': expected a non-negative whole number, got '-3'");
  EXPECT_EQ(error_of("events:\n  - {at: 1, power_cut: maybe}\n"), "f.yaml:2:24: 'events[0].power_cut': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("events:\n  - {at: 1, power_cut: false}\n"),
            "f.yaml:2:24: 'events[0].power_cut': must be true (or leave the event out)");
  EXPECT_EQ(error_of(""), "");  // empty file: no faults
}

TEST(FaultYaml, ErrorsFromAFileNameIt) {
  const std::string path = ::testing::TempDir() + "faults_bad.yaml";
  std::ofstream(path) << "all:\n  dorp: 1\n";
  try {
    load_fault_file(path);
    ADD_FAILURE() << "accepted";
  } catch (const FaultConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2:3: 'all.dorp': unknown key (allowed: drop, bit_error_rate, delay_ms)");
  }
  try {
    load_fault_file("/nonexistent/faults.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const FaultConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/faults.yaml: cannot open file (No such file or directory)");
  }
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
  const auto [id, v] = parse_id_value("7=0.5");
  EXPECT_EQ(id, 7);
  EXPECT_DOUBLE_EQ(v, 0.5);
  EXPECT_THROW(parse_id_value("7:0.5"), FaultConfigError);
  EXPECT_THROW(parse_id_value("254=1"), FaultConfigError);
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
