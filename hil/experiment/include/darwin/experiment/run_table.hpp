#pragma once
// Reading darwin-sim's ground-truth CSV and darwin-walk's log: a file as numeric columns by name, the
// two verdicts every walking check starts from (how far, did it fall), and the foot-relative ZMP
// tracking error. Used by the closed-loop tests, the benchmarks and darwin-experiment.
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace darwin::experiment {

// A CSV file as numeric columns by name (non-numeric cells read as NaN).
struct Table {
  std::map<std::string, std::vector<double>> columns;
  std::size_t rows = 0;
  // Throws std::runtime_error naming the column if the file has none by that name.
  const std::vector<double>& col(const std::string& name) const;
  bool has(const std::string& name) const { return columns.count(name) != 0; }
};

// An empty Table if the file cannot be read or has no header. Leading lines starting with '#' are skipped.
Table read_csv(const std::filesystem::path& path);

// The point (px, py) in the planar frame at (x, y) with heading yaw (world x/y rotated by -yaw).
inline std::pair<double, double> in_heading_frame(double px, double py, double x, double y, double yaw) {
  const double dx = px - x, dy = py - y;
  return {std::cos(yaw) * dx + std::sin(yaw) * dy, -std::sin(yaw) * dx + std::cos(yaw) * dy};
}

// Trunk displacement between the first and last ground-truth rows in the robot's initial heading
// frame, and the heading change, unwrapped. NaN without rows.
struct Progress {
  double forward = NAN, left = NAN, heading = NAN;
};
Progress progress(const Table& truth);

// True if any ground-truth row says the robot has fallen.
bool fell(const Table& truth);

// Foot-relative ZMP tracking error, the measure the walking benchmarks judge by: per walking period,
//   (true CoP - actual support point) - (ZMP reference - planned support point),
// expressed in the support foot's frame (the actual foot's point is its ankle axis, recovered from the
// ground truth's sole centre by SoleGeometry), so that the drift between where the robot is and where the
// plan thinks it is does not count as tracking error (report the common-frame figure beside it).
// The support point is the stance sole in single support; in double support it is interpolated between
// the two soles by the reference's progress from one planned foot to the other (the projection of the
// ZMP reference onto the line between the planned feet), with the same fraction applied to the actual
// soles. Inputs: darwin-sim's ground truth (t, cop_x/y, force_l/r, sole_l*/sole_r*) and darwin-walk's log
// (t_run, phase, zmp_ref_x/y, foot_l_*/foot_r_*); the ground-truth row taken is the one written after the
// period's bulk read (t_run + period). Periods without ground contact or standing are skipped.
struct TrackingError {
  double rms_m = NAN;                        // over all walking periods with contact
  double single_support_rms_m = NAN, double_support_rms_m = NAN;
  long samples = 0, single_support_samples = 0;
};

// Where darwin-sim's sole_* point (the centre of the sole box) lies from darwin-walk's foot_* point (the
// ankle axis above the sole plane), in the foot's frame: 0.001 m back and 0.011 m outward
// (docs/darwin-op-model.md section 6.1). Both support points must be the same point of the foot, or
// an 11 mm sideways offset counts as tracking error.
struct SoleGeometry {
  double centre_back_m = 0.001, centre_outward_m = 0.011;
};

// `from_t` / `to_t` (controller t_run, s) restrict the periods counted (e.g. the 2 s after a push).
TrackingError foot_relative_tracking(const Table& truth, const Table& controller, double period_s = 0.01,
                                     double from_t = -INFINITY, double to_t = INFINITY, const SoleGeometry& sole = {});

// The ankle-axis point (x, y) of foot 0 (left) or 1 (right) from the ground truth's sole centre.
std::pair<double, double> ankle_point_from_sole(double sole_x, double sole_y, double sole_yaw, int foot,
                                                const SoleGeometry& sole = {});

// Peak magnitude (m/s^3) of the horizontal COM jerk in the ground truth (columns t, com_x, com_y) over
// rows with from_t <= t <= to_t: the COM smoothed by a centred 5-row moving average (50 ms at 10 ms
// rows, so that the encoder-free truth's numerical noise is not amplified by 1/h^3), then the central
// third difference (x[i+2] - 2x[i+1] + 2x[i-1] - x[i-2]) / (2h^3). NaN with fewer than 9 rows.
double peak_com_jerk(const Table& truth, double from_t, double to_t);

// Touch-down timing of the swing feet against the plan. Per step of the controller log (a run of rows
// with phase 2, single support; the swing foot is the planned foot that is higher halfway through it):
//   planned: the end of single support, i.e. the first row after the run, at its ground-truth row
//            t_run + period (the row written after that period's bulk read);
//   actual:  the first ground-truth row at or after the step's second half (t_run of its middle row +
//            period; the foot still carries load as it lifts) whose force_l / force_r for the swing foot
//            exceeds `threshold_n`, looked for up to the row of the last double-support period.
// dt = actual - planned: negative is early; 0 means the contact first shows in the period in which the
// plan puts the foot down (the resolution is one period). The swing sole's pitch and roll at contact are
// the ground truth's sole_*pitch / sole_*roll (pitch < 0: toe up, heel first). Steps whose contact is
// not found (or whose end is past the log) count in `missed`.
struct Touchdown {
  int foot = 0;                   // 0 left, 1 right (the swing foot)
  double planned_t = NAN, actual_t = NAN, dt_s = NAN;  // ground-truth time (s)
  double pitch_rad = NAN, roll_rad = NAN;              // swing sole at contact
};
struct TouchdownTiming {
  std::vector<Touchdown> steps;   // found contacts, in order
  long missed = 0;
  double median_dt_s = NAN, min_dt_s = NAN, max_dt_s = NAN;
  double median_pitch_rad = NAN, min_pitch_rad = NAN, max_pitch_rad = NAN;
  long count() const { return static_cast<long>(steps.size()); }
};
TouchdownTiming touchdown_timing(const Table& truth, const Table& controller, double threshold_n = 5.0,
                                 double period_s = 0.01);

}  // namespace darwin::experiment
