#include "operator_panel.hpp"

#include <algorithm>

#include "darwin/protocols/control_table.hpp"

namespace darwin::controller::app {

namespace cm = darwin::protocols::cm730;

const char* to_string(PanelState s) {
  switch (s) {
    case PanelState::Checking: return "checking";
    case PanelState::Ready: return "ready";
    case PanelState::Walking: return "walking";
    case PanelState::Stopping: return "stopping";
    case PanelState::Fault: return "fault";
  }
  return "?";
}

OperatorPanel::OperatorPanel(const ButtonParams& params, bool buttons, BalanceMode initial)
    : params_(params),
      buttons_(buttons),
      state_(buttons ? PanelState::Ready : PanelState::Walking),
      mode_(initial) {}

bool OperatorPanel::pressed(std::uint8_t buttons, int bit) const {
  const auto m = static_cast<std::uint8_t>(1u << bit);
  return (buttons & m) && !(last_buttons_ & m);
}

bool OperatorPanel::update(const PanelInput& in) {
  bool started = false;
  const bool mode_press = buttons_ && pressed(in.buttons, params_.mode_bit);
  const bool start_press = buttons_ && pressed(in.buttons, params_.start_bit);
  last_buttons_ = in.buttons;
  switch (state_) {
    case PanelState::Checking:
    case PanelState::Fault:
      break;
    case PanelState::Ready:
      if (in.stop_requested) {
        finished_ = true;
      } else if (start_press) {
        state_ = PanelState::Walking;
        started = true;
      } else if (mode_press) {
        const auto& m = params_.modes;
        const auto at = std::find(m.begin(), m.end(), mode_);
        mode_ = (at == m.end() || at + 1 == m.end()) ? m.front() : *(at + 1);
      }
      break;
    case PanelState::Walking:
      if (in.stop_requested || start_press || in.schedule_done) {
        state_ = PanelState::Stopping;
        exit_after_stop_ = in.stop_requested || !buttons_;
      }
      break;
    case PanelState::Stopping:
      exit_after_stop_ = exit_after_stop_ || in.stop_requested;
      if (in.standing) {
        if (exit_after_stop_) finished_ = true;
        else state_ = PanelState::Ready;
      }
      break;
  }
  return started;
}

io::Indicators OperatorPanel::indicators_for(PanelState state, BalanceMode mode) {
  io::Indicators i;
  switch (state) {
    case PanelState::Checking: i.head = cm::make_color(255, 128, 0); break;
    case PanelState::Ready: i.head = cm::make_color(0, 255, 0); break;
    case PanelState::Walking: i.head = cm::make_color(0, 0, 255); break;
    case PanelState::Stopping: i.head = cm::make_color(0, 255, 255); break;
    case PanelState::Fault: i.head = cm::make_color(255, 0, 0); break;
  }
  switch (mode) {
    case BalanceMode::Preview: i.eye = cm::make_color(255, 255, 255), i.panel = 1; break;
    case BalanceMode::Gyro: i.eye = cm::make_color(0, 255, 0), i.panel = 2; break;
    case BalanceMode::Fuzzy: i.eye = cm::make_color(255, 0, 255), i.panel = 3; break;
    case BalanceMode::Lqr: i.eye = cm::make_color(255, 255, 0), i.panel = 4; break;
    case BalanceMode::GyroStep: i.eye = cm::make_color(0, 255, 255), i.panel = 5; break;
    case BalanceMode::FuzzyStep: i.eye = cm::make_color(255, 128, 0), i.panel = 6; break;
  }
  return i;
}

}  // namespace darwin::controller::app
