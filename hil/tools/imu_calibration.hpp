#pragma once
// dxl imu-calibrate, the measurement (no bus, no terminal): the guided sequence of steps over a
// stream of CM730 IMU samples, stillness and motion detection, the gyro's dps per count from two
// opposite turns of a known angle, and the accelerometer's zero and counts per g from six static
// poses. The command (imu_calibrate_command.cpp) feeds it samples read over the bus and shows its
// prompts; tests feed it synthetic streams. hil/README.md ("dxl imu-calibrate") explains the method.
#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dxl_tool::imu {

// Channel order of Sample::c (not the register order): GYRO_X, GYRO_Y, GYRO_Z, ACCEL_X, ACCEL_Y, ACCEL_Z.
enum Channel : int { kGx = 0, kGy, kGz, kAx, kAy, kAz, kChannels };
extern const char* const kChannelNames[kChannels];

struct Sample {
  double t = 0.0;  // s since the first sample
  std::array<int, kChannels> c{};
};

// Where the samples come from. next() blocks until the next sample (about one period later) and
// throws dxl_tool::Failure when the bus fails.
class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual Sample next() = 0;
};

struct Settings {
  double angle_deg = 360.0;   // the known angle of each turn
  double still_s = 1.0;       // a still window this long gives a pose's mean
  double guard_s = 0.3;       // still time kept between a turn and the windows that give its zero
  double timeout_s = 20.0;    // longest wait for motion or for stillness in one step
  bool guided = true;         // false: --scripted (no prompts, each step starts when the robot moves)
  // Still: every gyro channel's standard deviation and, once the zero is known, its mean's distance
  // from it; every accelerometer channel's range (max - min).
  double gyro_sd_max = 1.5;      // counts
  double gyro_zero_tol = 3.0;    // counts
  double accel_range_max = 8.0;  // counts (0.06 g)
  // Motion: a gyro channel this far from the zero, or an accelerometer channel this far from the last
  // still window's mean.
  double motion_gyro = 10.0;   // counts
  double motion_accel = 20.0;  // counts
};

// Mean and spread of samples [first, last] (inclusive).
struct Window {
  std::size_t first = 0, last = 0;
  double t0 = 0.0, t1 = 0.0;
  std::array<double, kChannels> mean{}, sd{};
  std::array<int, kChannels> min{}, max{};
  double mid() const { return 0.5 * (t0 + t1); }
};
Window window_stats(const std::vector<Sample>& samples, std::size_t first, std::size_t last);
// Empty if `w` is still by `s` (gyro means checked against `gyro_zero` when given), else why not.
std::string not_still_reason(const Window& w, const Settings& s, const std::array<double, 3>* gyro_zero);

// One turn between two still windows: the gyro counts minus the zero (interpolated linearly in time
// between the windows' means) integrated over the samples strictly between them (trapezoids).
struct Turn {
  std::array<double, 3> integral{};  // counts * s, GYRO_X, GYRO_Y, GYRO_Z
  double t0 = 0.0, t1 = 0.0;         // the integration interval
  double peak = 0.0;                 // largest |GYRO_Z - zero|, counts
  int saturated_samples = 0;         // samples with a gyro channel at 0 or 1023
  Window before, after;
};
Turn integrate_turn(const std::vector<Sample>& samples, const Window& before, const Window& after);

// The accelerometer from six still poses. Means: ACCEL_X, Y, Z of, in this order, upright,
// upside down, on its back, on its front, on its left side, on its right side. Per axis the pair
// along it gives zero = (a+ + a-) / 2 and counts per g = (a+ - a-) / 2; then a few rounds correct
// for poses that were not exactly along the axis (each pose's off-axis readings, through the current
// zero and scale, give the share of gravity that was not along it). Z's scale is signed: negative
// when ACCEL_Z reads below its zero upright.
struct AccelFit {
  std::array<double, 3> zero{};
  std::array<double, 3> counts_per_g{};  // signed (Z negative = accel_z_sign -1)
};
AccelFit fit_accel(const std::array<std::array<double, 3>, 6>& pose_means);

struct Result {
  double angle_deg = 0.0;
  double gyro_dps_per_count = 0.0;      // 2 A / (I_ccw - I_cw)
  double ccw_dps_per_count = 0.0, cw_dps_per_count = 0.0;  // each turn alone
  Turn ccw, cw;
  std::array<double, 3> gyro_zero{};     // mean over every still window
  std::array<double, 3> gyro_zero_sd{};  // the samples' spread about their window means (noise)
  int accel_z_sign = 1;
  std::array<double, 3> accel_zero{};
  std::array<double, 3> accel_counts_per_g{};  // magnitudes
  std::vector<std::pair<std::string, Window>> poses;  // every step's still window, in step order
  double sample_period_s = 0.0;  // mean over the run
  std::size_t samples = 0;
};

// Prompts and progress. say: a line of progress; ask: a prompt, then wait for Enter (guided only;
// returns false if the user's input ended).
struct Ui {
  std::function<void(const std::string&)> say;
  std::function<bool(const std::string&)> ask;
};

// Runs the whole sequence. Throws dxl_tool::Failure (kCalibration) naming the step and what was
// wrong, or whatever the source throws.
Result calibrate(SampleSource& source, const Settings& settings, const Ui& ui);

// The step sequence, as prompts (for the README and the scenario): name, instruction.
struct StepInfo {
  const char* name;
  std::string instruction;
};
std::vector<StepInfo> steps(const Settings& settings);

// The result as YAML for darwin-walk --config (the imu keys), with the measured values that have no
// controller key yet as comments; and as one JSON object.
std::string result_yaml(const Result& r, const std::string& header_comment);
std::string result_json(const Result& r, const std::string& out_path);
// A few lines for people.
std::string result_text(const Result& r);

}  // namespace dxl_tool::imu
