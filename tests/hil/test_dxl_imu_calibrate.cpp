// `dxl imu-calibrate --scripted` against darwin-sim (ODE plant) running
// assets/scenarios/imu-calibration.yaml: the robot held, turned and laid down as the tool's steps
// ask. The simulated unit has a configured gyro scale and zeros off 512; the tool must recover the
// scale within 3 % and the accelerometer zeros within 2 counts, and fail with one line (writing
// nothing) when it cannot. The measurement itself on synthetic streams: test_imu_calibration.cpp.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using darwin::hil::test::BackgroundProcess;
using darwin::hil::test::line_count;
using darwin::hil::test::ProcessResult;
using darwin::hil::test::run_process;

const std::string kScenario = std::string(DARWIN_ASSETS_DIR) + "/scenarios/imu-calibration.yaml";

std::string temp_dir() {
  std::string t = (fs::temp_directory_path() / "dxl-imu-XXXXXX").string();
  if (!::mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
  return t;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// darwin-sim on a pty in its own directory; waits for the link.
class Sim {
 public:
  Sim(std::vector<std::string> options, bool lockstep = true) : dir_(temp_dir()), link_(dir_ + "/sim") {
    std::vector<std::string> args{DARWIN_SIM_EXE, "--pty", link_};
    if (lockstep) args.insert(args.end(), {"--clock", "lockstep"});
    args.insert(args.end(), options.begin(), options.end());
    proc_ = std::make_unique<BackgroundProcess>(args, dir_, "darwin-sim");
    const auto end = std::chrono::steady_clock::now() + 20s;
    std::error_code ec;
    while (!fs::is_symlink(link_, ec) && proc_->running() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(5ms);
    ready_ = fs::is_symlink(link_, ec);
  }
  ~Sim() {
    proc_->signal(SIGTERM);
    proc_->wait(10s);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  bool ready() const { return ready_; }
  const std::string& dir() const { return dir_; }
  const std::string& link() const { return link_; }
  std::string stderr_text() { return proc_->wait(0ms).err; }

 private:
  std::string dir_, link_;
  std::unique_ptr<BackgroundProcess> proc_;
  bool ready_ = false;
};

// An ODE darwin-sim holding the robot through the calibration scenario.
std::vector<std::string> held(std::vector<std::string> extra, const std::string& scenario = kScenario) {
  std::vector<std::string> a{"--plant", "ode", "--scenario", scenario};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// `dxl --port SIM --json imu-calibrate --scripted ARGS`; lockstep unless told otherwise.
ProcessResult calibrate(const Sim& sim, std::vector<std::string> args, bool lockstep = true,
                        std::chrono::milliseconds timeout = 90s) {
  std::vector<std::string> a{DXL_BINARY, "--port", sim.link(), "--timeout-ms", "100", "--json", "imu-calibrate", "--scripted"};
  if (lockstep) a.insert(a.end(), {"--clock", "lockstep"});
  a.insert(a.end(), args.begin(), args.end());
  return run_process(a, timeout);
}

double number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\":(-?[0-9.eE+-]+)"))) return NAN;
  return std::stod(m[1]);
}

std::array<double, 3> triple(const std::string& json, const std::string& key) {
  std::smatch m;
  std::array<double, 3> v{NAN, NAN, NAN};
  if (!std::regex_search(json, m, std::regex("\"" + key + "\":\\[([^,]+), ([^,]+), ([^\\]]+)\\]"))) return v;
  for (int i = 0; i < 3; ++i) v[i] = std::stod(m[i + 1]);
  return v;
}

void expect_accel_zero(const std::string& json, const std::array<double, 3>& truth) {
  const auto z = triple(json, "accel_zero_counts");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(z[i], truth[i], 2.0) << "ACCEL_" << "XYZ"[i] << "\n" << json;
}

// One error line on stderr, nothing on stdout (--json), exit `code`, and the message.
void expect_one_error_line(const ProcessResult& r, int code, const std::string& text) {
  EXPECT_EQ(r.exit_code, code) << r.out << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("dxl: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(DxlImuCalibrate, RecoversTheOlderGyroScaleAndANon512AccelZero) {
  Sim sim(held({"--gyro-scale", "0.896", "--gyro-zero", "511.6,512.3,512.4", "--accel-zero", "517,509,514"}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const std::string out = sim.dir() + "/imu.yaml";
  const ProcessResult r = calibrate(sim, {"--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NEAR(number(r.out, "gyro_dps_per_count") / 0.896, 1.0, 0.03) << r.out;
  EXPECT_EQ(number(r.out, "accel_z_sign"), 1);
  expect_accel_zero(r.out, {517, 509, 514});
  const auto g = triple(r.out, "gyro_zero_counts");
  const std::array<double, 3> gyro_zero{511.6, 512.3, 512.4};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], gyro_zero[i], 0.5) << r.out;
  // The file: darwin-walk's keys, the others commented.
  const std::string y = slurp(out);
  EXPECT_NE(y.find("\nimu:\n  gyro_dps_per_count: 0.89"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  accel_z_sign: 1"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  accel_zero_counts: ["), std::string::npos) << y;
  for (const auto& e : fs::directory_iterator(sim.dir())) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  if (std::string(DARWIN_WALK_EXE).size()) {  // darwin-walk reads it as its --config
    const ProcessResult w = run_process({DARWIN_WALK_EXE, "--config", out, "--print-gains"}, 60s);
    EXPECT_EQ(w.exit_code, 0) << w.err;
  }
}

TEST(DxlImuCalibrate, AWrongKnownAngleGivesAWrongScale) {
  // The same unit, but the tool is told the turns were 300 deg: the scale comes out 300/360 of the
  // truth, far outside 3 % - the recovery above is not something the comparison would pass anyway.
  Sim sim(held({"--gyro-scale", "0.896", "--accel-zero", "517,509,514"}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = calibrate(sim, {"--angle-deg", "300"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const double s = number(r.out, "gyro_dps_per_count");
  EXPECT_GT(std::abs(s / 0.896 - 1.0), 0.10) << r.out;
  EXPECT_NEAR(s, 0.896 * 300 / 360, 0.01) << r.out;
}

TEST(DxlImuCalibrate, DefaultScaleAndANegativeAccelZ) {
  Sim sim(held({"--accel-z-sign", "-1", "--accel-zero", "510,515,508"}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = calibrate(sim, {});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NEAR(number(r.out, "gyro_dps_per_count") / 0.448, 1.0, 0.03) << r.out;
  EXPECT_EQ(number(r.out, "accel_z_sign"), -1) << r.out;
  expect_accel_zero(r.out, {510, 515, 508});
}

TEST(DxlImuCalibrate, WebotsScaleWithAZeroBetweenCounts) {
  // At 3.125 dps/count the gyro reads one constant count at rest: GYRO_Z's zero 512.4 is seen as
  // ~512.1. Each 360 deg turn alone is off by about 1.5 %; the two opposite turns cancel it.
  Sim sim(held({"--gyro-scale", "webots", "--gyro-zero", "511.6,512.3,512.4", "--accel-zero", "517,509,514"}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = calibrate(sim, {});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NEAR(number(r.out, "gyro_dps_per_count") / 3.125, 1.0, 0.03) << r.out;
  expect_accel_zero(r.out, {517, 509, 514});
}

TEST(DxlImuCalibrate, RealtimeClock) {
  // Both at wall-clock pace (the bench with a real robot): samples stamped by the clock, ~35 s.
  Sim sim(held({"--gyro-scale", "0.896", "--accel-zero", "517,509,514"}), /*lockstep=*/false);
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = calibrate(sim, {}, /*lockstep=*/false, 100s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NEAR(number(r.out, "gyro_dps_per_count") / 0.896, 1.0, 0.03) << r.out;
  expect_accel_zero(r.out, {517, 509, 514});
}

TEST(DxlImuCalibrate, SaturatedTurnIsOneLineAndKeepsTheOldFile) {
  // 0.2 dps/count: the scenario's 144 deg/s peak is 720 counts, beyond the 10-bit range.
  Sim sim(held({"--gyro-scale", "0.2"}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const std::string out = sim.dir() + "/imu.yaml";
  std::ofstream(out) << "old\n";
  const ProcessResult r = calibrate(sim, {"--out", out});
  expect_one_error_line(r, 4, "step 2/8 (turn_ccw): the gyro saturated");
  EXPECT_EQ(slurp(out), "old\n");
  for (const auto& e : fs::directory_iterator(sim.dir())) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(DxlImuCalibrate, TooSmallATurnIsOneLine) {
  // 90 deg turns at 3.125 dps/count: 29 counts*s, under the 50 the tool needs.
  std::string text = slurp(kScenario);
  text = std::regex_replace(text, std::regex("angle_deg: 360"), "angle_deg: 90");
  text = std::regex_replace(text, std::regex("angle_deg: -360"), "angle_deg: -90");
  const std::string dir = temp_dir(), scenario = dir + "/ninety.yaml";
  std::ofstream(scenario) << text;
  Sim sim(held({"--gyro-scale", "webots"}, scenario));
  std::error_code ec;
  fs::remove_all(dir, ec);  // darwin-sim has read it
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const std::string out = sim.dir() + "/imu.yaml";
  const ProcessResult r = calibrate(sim, {"--angle-deg", "90", "--out", out});
  expect_one_error_line(r, 4, "turn too small: GYRO_Z integrated");
  EXPECT_FALSE(fs::exists(out));
}

TEST(DxlImuCalibrate, NoTurnIsOneLine) {
  // A robot that just stands: the first step (upright, still) passes, then nothing turns it.
  Sim sim({"--plant", "ode", "--scenario", std::string(DARWIN_ASSETS_DIR) + "/scenarios/stand.yaml"});
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = calibrate(sim, {"--timeout-s", "3"});
  expect_one_error_line(r, 4, "step 2/8 (turn_ccw): no motion within 3 s");
}

TEST(DxlImuCalibrate, NoCm730IsOneLine) {
  Sim sim({"--plant", "ideal", "--silent", "200"});
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const std::string out = sim.dir() + "/imu.yaml";
  const ProcessResult r = calibrate(sim, {"--out", out}, true, 30s);
  expect_one_error_line(r, 1, "no CM730 answers at ID 200");
  EXPECT_FALSE(fs::exists(out));
}

TEST(DxlImuCalibrate, GuidedWithoutATerminalIsOneLine) {
  // Guided mode prompts and waits for Enter; with stdin at its end it stops at the first prompt.
  Sim sim(held({}));
  ASSERT_TRUE(sim.ready()) << sim.stderr_text();
  const ProcessResult r = run_process({DXL_BINARY, "--port", sim.link(), "imu-calibrate", "--clock", "lockstep"}, 30s);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.out.find("step 1/8 (upright): hold the robot still, upright"), std::string::npos) << r.out;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the input ended before Enter (no terminal? use --scripted)"), std::string::npos) << r.err;
}

TEST(DxlImuCalibrate, BadArgumentsBeforeThePort) {
  const ProcessResult a = run_process({DXL_BINARY, "--port", "/nonexistent", "imu-calibrate", "--angle-deg", "0"});
  EXPECT_EQ(a.exit_code, 2) << a.err;
  EXPECT_EQ(line_count(a.err), 1) << a.err;
  const ProcessResult b = run_process({DXL_BINARY, "--port", "/nonexistent", "imu-calibrate", "--out", "/nonexistent/dir/imu.yaml"});
  EXPECT_EQ(b.exit_code, 2) << b.err;
  EXPECT_NE(b.err.find("no directory /nonexistent/dir"), std::string::npos) << b.err;
  const ProcessResult c = run_process({DXL_BINARY, "--port", "/nonexistent", "imu-calibrate", "--scripted"});
  EXPECT_EQ(c.exit_code, 3) << c.err;  // the port itself
  EXPECT_EQ(line_count(c.err), 1) << c.err;
}

}  // namespace
