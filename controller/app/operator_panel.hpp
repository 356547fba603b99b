#pragma once
// OperatorPanel: what the robot's own buttons and LEDs do, as the ROBOTIS demo users expect. A pure
// state machine, fed once per control period; WalkLoop acts on what it says.
//
//   state      head LED   when
//   Checking   orange     connect(): the start-up checks (io::DxlRobot), before anything moves
//   Ready      green      standing, waiting for START; MODE picks the next balance mode
//   Walking    blue       walking the schedule
//   Stopping   cyan       START again, the schedule's end or SIGTERM: finish the step, stand
//   Fault      red        fall, pattern-generator failure, a failed start-up check
//
// The eye LED shows the balance mode (preview white, gyro green, fuzzy magenta, lqr yellow) and the
// back panel its number (1..4 in binary). Without buttons (the default) the run starts in Walking and
// ends after Stopping; with buttons it starts in Ready, goes back to Ready after each stop, and only a
// stop request (SIGTERM) ends it (from Ready at once; while walking, after the stop).
#include <cstdint>
#include <vector>

#include "darwin/controller/io/robot.hpp"
#include "walk_config.hpp"

namespace darwin::controller::app {

enum class PanelState : std::uint8_t { Checking, Ready, Walking, Stopping, Fault };
const char* to_string(PanelState s);

struct PanelInput {
  std::uint8_t buttons = 0;     // CM730 BUTTON as read this period (0 when it did not answer)
  bool stop_requested = false;  // SIGTERM / SIGINT
  bool schedule_done = false;   // the schedule's time has run out (Walking only)
  bool standing = false;        // the plan stands still (no step in progress or queued)
};

class OperatorPanel {
 public:
  // `buttons` false: no buttons (Walking from the start). Modes cycle through `params.modes`,
  // starting from `initial` (validate()d: non-empty, bits 0..7 and distinct).
  OperatorPanel(const ButtonParams& params, bool buttons, BalanceMode initial);

  // One period. Returns true on the period the walk (re)starts: the schedule's clock starts there.
  bool update(const PanelInput& in);
  // A fault ends the run (the caller releases the robot or holds it).
  void fault() { state_ = PanelState::Fault; }

  PanelState state() const { return state_; }
  BalanceMode mode() const { return mode_; }
  // The run is over: stop stepping the loop (after a stop in Stopping, or a stop request in Ready).
  bool finished() const { return finished_; }
  // LEDs for the present state and mode.
  io::Indicators indicators() const { return indicators_for(state_, mode_); }
  static io::Indicators indicators_for(PanelState state, BalanceMode mode);

 private:
  bool pressed(std::uint8_t buttons, int bit) const;  // rising edge since the last period
  ButtonParams params_;
  bool buttons_;
  PanelState state_;
  BalanceMode mode_;
  std::uint8_t last_buttons_ = 0;
  bool exit_after_stop_ = false;
  bool finished_ = false;
};

}  // namespace darwin::controller::app
