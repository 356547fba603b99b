#pragma once
// WalkLoop: darwin-walk's control loop, without the command line. Start-up (glide from where the
// servos are to the standing pose, settle), then once per period: state estimate from the last bus
// read, the balance mode's input (u_s or IMU joint feedback), one pattern-generator tick, one bus
// exchange (goals out, sensors in, the previous row logged while the robot answers), fall detection
// and the stop policy (on a stop request or at the end of the schedule: finish the step and stand;
// on a fall: release the torque). It never prints: run() says how the walk ended and its statistics.
//
// Made in two steps so that darwin-walk refuses bad input before it opens the port: create() builds
// everything the configuration could refuse, open_log() opens the CSV log, run() walks a connected robot.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "csv_log.hpp"
#include "fault_policy.hpp"
#include "operator_panel.hpp"
#include "darwin/controller/fuzzy_supervisor.hpp"
#include "darwin/controller/io/robot.hpp"
#include "darwin/controller/servo_lag.hpp"
#include "darwin/controller/state_estimator.hpp"
#include "darwin/controller/step_adjuster.hpp"
#include "darwin/controller/swing_feedback.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"
#include "tick_clock.hpp"
#include "walk_config.hpp"
#include "walk_schedule.hpp"

namespace darwin::controller::app {

// darwin-walk's exit codes (controller/app/README.md).
inline constexpr int kExitOk = 0, kExitUsage = 2, kExitPort = 3, kExitRobot = 4, kExitFell = 5, kExitBus = 6;

struct WalkLoopOptions {
  ClockMode clock = ClockMode::Realtime;
  // When it becomes true (a signal handler, another thread): finish the step and stand. May be null.
  const std::atomic<bool>* stop = nullptr;
  // The CM730's buttons run the walk (operator_panel.hpp): stand Ready until START, walk the
  // schedule, START again to stop, MODE to pick the balance mode; only `stop` ends the run.
  bool buttons = false;
};

struct WalkStats {
  double walked_s = 0;        // controller time from the first walking tick to the last one sent
  long steps = 0;             // single-support phases begun
  double zmp_rms_m = 0;       // measured ZMP vs its reference over the walking periods
  bool zmp_from_fsr = false;  // most of those measurements were the FSR feet's (else the IMU's cart-table ZMP)
  double u_s_rms = 0;         // |u_s| over the walking periods (m/s^3)
  int overruns = 0;           // realtime periods missed
  int clamped_goals = 0;      // goals clamped to the servo limits, summed over the periods
  int rate_limited_goals = 0; // goals held back by safety.max_goal_rate, summed over the periods
  int adjusted_steps = 0;     // landings moved by the recovery steps (gyro+step, fuzzy+step)
  int step_outs = 0;          // recoveries from standing begun (a step out, then the feet closed)
  FaultCounts faults;         // stale and failed periods (fault_policy.hpp)
  hil::BusStats bus;          // at the end of the run
};

struct WalkResult {
  int exit_code = kExitOk;  // kExitOk, kExitUsage (log write), kExitRobot (incl. servo alarm, DXL power), kExitFell or kExitBus
  // How it ended: "schedule done", "interrupted", "fall detected (...)", "pattern generator: ...", ...;
  // when !completed, the whole error line ("lost the robot: ...").
  std::string reason;
  // false: the run was cut off (the bus was lost) and `stats` stop there; true: it came to its end
  // (standing, or released after a fall).
  bool completed = true;
  std::string log_error;  // non-empty when a log write failed (the walk then stopped)
  BalanceMode balance_mode = BalanceMode::Gyro;  // at the end (MODE may have changed it)
  int walks = 0;          // times the schedule was started (1 without buttons)
  WalkStats stats;
};

class WalkLoop {
 public:
  // Builds the pattern generator, the supervisor and the estimators from `config` (already
  // validate()d). nullptr with `error` set (one line) when one of them refuses it.
  static std::unique_ptr<WalkLoop> create(const WalkConfig& config, std::string& error);

  // The controller CSV log's columns, in order (controller/app/README.md).
  static std::vector<std::string> log_columns();
  // Opens (truncates) the log at `path`; false with `error` set when it cannot.
  bool open_log(const std::string& path, std::string& error);

  // Walks `schedule` on `robot` (connected), then finishes the step and stands; holds the standing
  // pose with torque on at the end, releases the robot after a fall.
  WalkResult run(io::Robot& robot, std::span<const WalkSegment> schedule, const WalkLoopOptions& options);

  const WalkingPatternGenerator& generator() const { return generator_; }

 private:
  WalkLoop(const WalkConfig& config, WalkingPatternGenerator generator, FuzzySupervisor supervisor,
           AttitudeFilter trunk, StateEstimator estimator, StepAdjuster adjuster, const TickOutput& standing);

  // What the balance mode adds to a tick, and what the log shows of it.
  struct BalanceTerms {
    TickInput input;
    Eigen::Vector3d err_x = Eigen::Vector3d::Zero(), err_y = Eigen::Vector3d::Zero();
    Eigen::Vector2d accel = Eigen::Vector2d::Zero();
    std::array<double, kFuzzyRules> weights{};
  };
  // Per-run state, reset by run().
  struct Run {
    io::Robot* robot = nullptr;
    const std::atomic<bool>* stop = nullptr;
    std::optional<TickClock> clock;
    io::RobotState state;
    std::array<double, io::kJoints> last_goals{};  // the goals last sent (for the rate limit)
    bool sent_any = false;
    int exit_code = kExitOk;
    std::string exit_reason;
    std::string log_error;
    WalkStats stats;
    // Sums behind the RMS figures.
    double zmp_err_sq = 0, u_s_sq = 0;
    long zmp_samples = 0, fsr_samples = 0, u_s_samples = 0;
    int last_step_index = 0;
    std::optional<io::Indicators> shown;  // the LEDs last written
    int walks = 0;
  };

  bool stop_requested() const { return run_.stop && run_.stop->load(); }
  // One period on the bus: the pose out (rate-limited, alarmed servos' gains scaled), the sensors in,
  // the fault policy told, the trunk filter updated, the clock waited for. false when the run must
  // end at once (faults_.verdict(): link lost, DXL power lost); other faults set the exit code and
  // reason, which stops the walk (finish the step, stand).
  bool exchange(const std::array<double, io::kJoints>& pose);
  // Glide to the standing pose and settle (framework start-up §6.1). false when the bus is lost.
  bool start_up(int move_ticks, int settle_ticks);
  // The state estimate from the last read (the answer to `sent`), every mode; u_s from it in fuzzy / lqr.
  BalanceTerms balance_terms(const TickOutput& sent);
  // Whole-robot pose for a tick: upper body held, legs compensated, IMU feedback in gyro mode.
  std::array<double, io::kJoints> pose_for(const TickOutput& out) const;
  // Adds to the leg goals of `pose` the servo velocity lead and the swing foot re-targeted from the
  // last read of the leg encoders (core/servo_lag.hpp, core/swing_feedback.hpp).
  void correct_legs(const TickOutput& out, std::array<double, io::kJoints>& pose);
  // Measured ZMP (walk frame) for the summary and the log: FSR feet when they answer, else cart-table.
  Eigen::Vector2d measured_zmp(const TickOutput& out);
  void fill_row(double t, double t_run, const WalkCommand& command, const BalanceTerms& balance,
                const TickOutput& out, const Eigen::Vector2d& zmp_meas, const std::array<double, io::kJoints>& pose,
                const OperatorPanel& panel);
  // Shows the panel's state on the robot's LEDs when it changed (a failed write is retried next period).
  void show(const OperatorPanel& panel);
  void write_pending_row();
  WalkResult lost(const std::string& what);
  WalkResult finish();

  WalkConfig config_;
  BalanceMode mode_;  // the balance mode in use (config_.balance_mode, then MODE presses)
  double omega_;      // sqrt(g / z_c) of the preview model, for the logged capture points
  ComplianceParams compliance_;
  WalkingPatternGenerator generator_;
  FuzzySupervisor supervisor_;
  AttitudeFilter trunk_;  // tilt for the fall check, the gyro feedback and the IMU ZMP
  StateEstimator estimator_;
  ServoLagCompensator lag_;
  SwingFootFeedback swing_feedback_;
  FaultPolicy faults_;
  StepAdjuster adjuster_;  // recovery steps, modes gyro+step and fuzzy+step
  TickOutput standing_;
  std::array<double, io::kJoints> stand_pose_{};
  CsvLog log_;
  std::vector<double> row_;  // one log row, reused: no allocation per tick once warm
  // A tick's row is written during the next tick's exchange, while the robot answers.
  bool row_pending_ = false;
  std::function<void()> while_waiting_;
  Run run_;
};

}  // namespace darwin::controller::app
