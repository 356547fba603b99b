// The robot's own buttons and LEDs (issue 11 item 2): darwin-walk --buttons against darwin-sim's ODE
// robot with assets/scenarios/buttons.yaml pressing MODE and START as a user would. Judged from the
// controller's log (its state, mode, and the CM730's LED registers read back over the bus each period)
// and from the simulator's ground truth (did it walk when told, stand when told, never fall).
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "darwin/experiment/run_table.hpp"
#include "sim_process.hpp"

namespace {

using darwin::experiment::fell;
using darwin::experiment::read_csv;
using darwin::experiment::Table;
using darwin::sim::apptest::Clock;
using darwin::sim::apptest::Process;
using darwin::sim::apptest::SimProcess;
using namespace std::chrono_literals;

// The LED colours the operator panel promises (controller/app/operator_panel.hpp), as CM730 15-bit
// words (5 bits each of red, green, blue from bit 0): written out here, not taken from the controller.
constexpr int kGreen = 0x03E0, kBlue = 0x7C00, kCyan = 0x7FE0, kMagenta = 0x7C1F, kYellow = 0x03FF, kWhite = 0x7FFF;
enum State { kChecking = 0, kReady = 1, kWalking = 2, kStopping = 3, kFault = 4 };

int head_for(int state) {
  switch (state) {
    case kReady: return kGreen;
    case kWalking: return kBlue;
    case kStopping: return kCyan;
    default: return -1;
  }
}
int eye_for(int mode) {
  const int eyes[] = {kWhite, kGreen, kMagenta, kYellow};  // preview, gyro, fuzzy, lqr
  return mode >= 0 && mode < 4 ? eyes[mode] : -1;
}

// The last whole line of a growing CSV file whose `column` (index) is `value` with t_run > after.
bool log_shows(const std::filesystem::path& path, std::size_t state_col, std::size_t t_run_col, int value, double after) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return false;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // possibly a partial line
    std::vector<double> v;
    std::size_t start = 0;
    while (start <= line.size()) {
      const auto end = line.find(',', start);
      v.push_back(std::atof(line.substr(start, end - start).c_str()));
      if (end == std::string::npos) break;
      start = end + 1;
    }
    if (v.size() > std::max(state_col, t_run_col) && static_cast<int>(v[state_col]) == value && v[t_run_col] > after) return true;
  }
  return false;
}

std::size_t column_index(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::size_t index = 0, start = 0;
  while (true) {
    const auto end = header.find(',', start);
    if (header.substr(start, end - start) == name) return index;
    if (end == std::string::npos) return static_cast<std::size_t>(-1);
    start = end + 1, ++index;
  }
}

TEST(Buttons, StartWalksStartStopsModePicksTheBalanceModeAndTheLedsFollow) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto truth_path = dir / "truth.csv", ctl_path = dir / "controller.csv";
  int exit_code = -1;
  std::string out, err;
  {
    SimProcess sim({"--plant", "ode", "--clock", "lockstep", "--log", truth_path.string(), "--scenario",
                    std::string(DARWIN_ASSETS_DIR) + "/scenarios/buttons.yaml"},
                   false);
    Process walk(DARWIN_WALK_EXE,
                 // Starting in gyro, whatever the default: MODE steps through the list from there.
                 {"--port", sim.link(), "--clock", "lockstep", "--timeout-margin-ms", "200", "--buttons", "--balance", "gyro",
                  "--walk", "0.1,0,0@60", "--log", ctl_path.string()},
                 dir, "darwin-walk");
    // The scenario's third START (10.2 s) starts the second walk; SIGTERM (the service stopping) well
    // into it, at a time no button is pressed.
    const auto deadline = Clock::now() + 180s;
    std::size_t state_col = static_cast<std::size_t>(-1), t_run_col = state_col;
    while (Clock::now() < deadline && walk.running()) {
      if (state_col == static_cast<std::size_t>(-1) && std::filesystem::exists(ctl_path)) {
        state_col = column_index(ctl_path, "panel_state");
        t_run_col = column_index(ctl_path, "t_run");
      }
      if (state_col != static_cast<std::size_t>(-1) && log_shows(ctl_path, state_col, t_run_col, kWalking, 12.0)) break;
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_TRUE(walk.running()) << walk.stderr_text();
    walk.signal(SIGTERM);
    exit_code = walk.wait(60s);
    out = walk.stdout_text();
    err = walk.stderr_text();
  }
  const Table truth = read_csv(truth_path), ctl = read_csv(ctl_path);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(exit_code, 0) << err;
  EXPECT_NE(out.find("interrupted"), std::string::npos) << out;
  EXPECT_NE(out.find("balance lqr"), std::string::npos) << out;
  EXPECT_NE(out.find("start-up checks passed"), std::string::npos) << out;
  EXPECT_FALSE(fell(truth));
  ASSERT_GT(ctl.rows, 500u);

  // The states in order, with the balance mode and controller time each began at.
  const auto &state = ctl.col("panel_state"), &mode = ctl.col("balance_mode"), &t_run = ctl.col("t_run");
  struct Span { int state, mode; double from; };
  std::vector<Span> spans;
  for (std::size_t k = 0; k < ctl.rows; ++k)
    if (spans.empty() || spans.back().state != state[k] || spans.back().mode != mode[k])
      spans.push_back({static_cast<int>(state[k]), static_cast<int>(mode[k]), t_run[k]});
  std::string seen;
  for (const auto& s : spans) seen += std::to_string(s.state) + "/" + std::to_string(s.mode) + "@" + std::to_string(s.from) + " ";
  // ready (gyro) -> MODE -> ready (fuzzy) -> START -> walking -> START -> stopping -> ready -> MODE ->
  // ready (lqr) -> START -> walking -> SIGTERM -> stopping.
  const std::vector<std::pair<int, int>> expected{{kReady, 1},   {kReady, 2}, {kWalking, 2}, {kStopping, 2}, {kReady, 2},
                                                  {kReady, 3},   {kWalking, 3}, {kStopping, 3}};
  ASSERT_EQ(spans.size(), expected.size()) << seen;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    EXPECT_EQ(spans[i].state, expected[i].first) << "span " << i << ": " << seen;
    EXPECT_EQ(spans[i].mode, expected[i].second) << "span " << i << ": " << seen;
  }
  // Each press acts in the period after the press is read (buttons at 3.0, 3.6, 7.6, 9.6, 10.2 s).
  const double presses[] = {3.0, 3.6, 7.6, 9.6, 10.2};
  const std::size_t acted[] = {1, 2, 3, 5, 6};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(spans[acted[i]].from, presses[i] + 0.01, 0.011) << seen;

  // The LEDs read back from the CM730 in every period show that period's state and mode.
  const auto &head = ctl.col("led_head"), &eye = ctl.col("led_eye");
  long wrong = 0;
  for (std::size_t k = 0; k < ctl.rows; ++k)
    if (head[k] != head_for(static_cast<int>(state[k])) || eye[k] != eye_for(static_cast<int>(mode[k]))) ++wrong;
  EXPECT_EQ(wrong, 0) << "rows whose LEDs read back do not show their state";

  // The ground truth: it walked only while walking, and stood still between the walks.
  const auto &tt = truth.col("t"), &x = truth.col("base_x");
  auto x_at = [&](double t) { return x[std::lower_bound(tt.begin(), tt.end(), t) - tt.begin()]; };
  EXPECT_NEAR(x_at(3.55), x_at(2.6), 0.003) << "moved before START";
  EXPECT_GT(x_at(7.6) - x_at(3.6), 0.25) << "did not walk after START";
  EXPECT_NEAR(x_at(10.15), x_at(spans[4].from + 0.2), 0.003) << "moved while ready";
  EXPECT_GT(x_at(12.0) - x_at(10.2), 0.08) << "did not walk after the second START";
  // Standing at the end (SIGTERM: finish the step, stand): both feet loaded, the trunk still.
  const auto &fl = truth.col("force_l"), &fr = truth.col("force_r");
  EXPECT_GT(fl.back(), 5.0);
  EXPECT_GT(fr.back(), 5.0);
  EXPECT_EQ(ctl.col("phase").back(), 0.0);
}

}  // namespace
