// OperatorPanel (controller/app/operator_panel.hpp): the buttons' state machine and its LED colours,
// period by period, without a robot.
#include <gtest/gtest.h>

#include "operator_panel.hpp"

namespace {

using namespace darwin::controller;
using namespace darwin::controller::app;

constexpr std::uint8_t kMode = 0x01, kStart = 0x02;  // the default bits

PanelInput held(std::uint8_t buttons, bool standing = true) {
  PanelInput in;
  in.buttons = buttons;
  in.standing = standing;
  return in;
}

TEST(OperatorPanel, WithoutButtonsItWalksAtOnceAndEndsWhenTheScheduleHasStoodStill) {
  OperatorPanel p(ButtonParams{}, false, BalanceMode::Gyro);
  EXPECT_EQ(p.state(), PanelState::Walking);
  EXPECT_FALSE(p.update(held(kStart, false)));  // buttons are ignored
  EXPECT_EQ(p.state(), PanelState::Walking);
  PanelInput done = held(0, false);
  done.schedule_done = true;
  p.update(done);
  EXPECT_EQ(p.state(), PanelState::Stopping);
  EXPECT_FALSE(p.finished());
  p.update(held(0, false));  // still finishing the step
  EXPECT_FALSE(p.finished());
  p.update(held(0, true));
  EXPECT_TRUE(p.finished());
}

TEST(OperatorPanel, StartWalksStartStopsAndItIsReadyAgain) {
  OperatorPanel p(ButtonParams{}, true, BalanceMode::Gyro);
  EXPECT_EQ(p.state(), PanelState::Ready);
  EXPECT_FALSE(p.update(held(0)));
  EXPECT_TRUE(p.update(held(kStart)));  // the press: the walk starts now
  EXPECT_EQ(p.state(), PanelState::Walking);
  EXPECT_FALSE(p.update(held(kStart, false)));  // still held: not a new press
  EXPECT_EQ(p.state(), PanelState::Walking);
  p.update(held(0, false));
  p.update(held(kStart, false));  // pressed again: stop
  EXPECT_EQ(p.state(), PanelState::Stopping);
  p.update(held(0, false));
  EXPECT_EQ(p.state(), PanelState::Stopping);
  p.update(held(0, true));
  EXPECT_EQ(p.state(), PanelState::Ready);
  EXPECT_FALSE(p.finished());
  // The schedule running out also stops it, and it comes back to Ready.
  p.update(held(kStart));
  PanelInput done = held(0, false);
  done.schedule_done = true;
  p.update(done);
  p.update(held(0, true));
  EXPECT_EQ(p.state(), PanelState::Ready);
}

TEST(OperatorPanel, ModeCyclesOnlyWhileReadyAndWraps) {
  ButtonParams params;
  params.modes = {BalanceMode::Gyro, BalanceMode::Fuzzy, BalanceMode::Lqr};
  OperatorPanel p(params, true, BalanceMode::Gyro);
  p.update(held(kMode));
  EXPECT_EQ(p.mode(), BalanceMode::Fuzzy);
  p.update(held(kMode));  // held, not pressed
  EXPECT_EQ(p.mode(), BalanceMode::Fuzzy);
  p.update(held(0));
  p.update(held(kMode));
  EXPECT_EQ(p.mode(), BalanceMode::Lqr);
  p.update(held(0));
  p.update(held(kMode));
  EXPECT_EQ(p.mode(), BalanceMode::Gyro) << "wraps round";
  // A mode not in the list starts the cycle from its first entry.
  OperatorPanel q(params, true, BalanceMode::Preview);
  q.update(held(kMode));
  EXPECT_EQ(q.mode(), BalanceMode::Gyro);
  // While walking MODE does nothing.
  p.update(held(0));
  p.update(held(kStart));
  p.update(held(kMode | kStart, false));
  EXPECT_EQ(p.mode(), BalanceMode::Gyro);
  EXPECT_EQ(p.state(), PanelState::Walking);
}

TEST(OperatorPanel, ConfiguredBitsAreTheOnesRead) {
  ButtonParams params;
  params.mode_bit = 1, params.start_bit = 0;  // the firmware source's pin names
  OperatorPanel p(params, true, BalanceMode::Gyro);
  p.update(held(0x02));
  EXPECT_EQ(p.state(), PanelState::Ready);
  EXPECT_EQ(p.mode(), BalanceMode::Fuzzy);
  EXPECT_TRUE(p.update(held(0x01)));
  EXPECT_EQ(p.state(), PanelState::Walking);
}

TEST(OperatorPanel, StopRequestEndsTheRunFromReadyAtOnceAndFromWalkingAfterTheStop) {
  OperatorPanel p(ButtonParams{}, true, BalanceMode::Gyro);
  PanelInput stop = held(0);
  stop.stop_requested = true;
  p.update(stop);
  EXPECT_TRUE(p.finished());

  OperatorPanel q(ButtonParams{}, true, BalanceMode::Gyro);
  q.update(held(kStart));
  stop.standing = false;
  q.update(stop);
  EXPECT_EQ(q.state(), PanelState::Stopping);
  EXPECT_FALSE(q.finished());
  q.update(held(0, true));  // stood still: the stop request is remembered
  EXPECT_TRUE(q.finished());

  // START pressed to stop, then SIGTERM while stopping: it ends instead of going back to Ready.
  OperatorPanel r(ButtonParams{}, true, BalanceMode::Gyro);
  r.update(held(kStart));
  r.update(held(0, false));
  r.update(held(kStart, false));
  r.update(stop);
  r.update(held(0, true));
  EXPECT_TRUE(r.finished());
}

TEST(OperatorPanel, LedsShowStateOnTheHeadAndModeOnTheEyesAndPanel) {
  using darwin::protocols::cm730::make_color;
  EXPECT_EQ(OperatorPanel::indicators_for(PanelState::Ready, BalanceMode::Gyro).head, make_color(0, 255, 0));
  EXPECT_EQ(OperatorPanel::indicators_for(PanelState::Walking, BalanceMode::Gyro).head, make_color(0, 0, 255));
  EXPECT_EQ(OperatorPanel::indicators_for(PanelState::Fault, BalanceMode::Gyro).head, make_color(255, 0, 0));
  const BalanceMode modes[] = {BalanceMode::Preview, BalanceMode::Gyro, BalanceMode::Fuzzy, BalanceMode::Lqr};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(OperatorPanel::indicators_for(PanelState::Ready, modes[i]).panel, i + 1);
    for (int j = 0; j < i; ++j)
      EXPECT_NE(OperatorPanel::indicators_for(PanelState::Ready, modes[i]).eye,
                OperatorPanel::indicators_for(PanelState::Ready, modes[j]).eye);
  }
  OperatorPanel p(ButtonParams{}, true, BalanceMode::Fuzzy);
  EXPECT_EQ(p.indicators(), OperatorPanel::indicators_for(PanelState::Ready, BalanceMode::Fuzzy));
  p.fault();
  EXPECT_EQ(p.state(), PanelState::Fault);
  EXPECT_EQ(p.indicators().head, make_color(255, 0, 0));
}

}  // namespace
