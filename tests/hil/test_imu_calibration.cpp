// dxl imu-calibrate's measurement (hil/tools/imu_calibration.cpp) on synthetic sample streams: a unit
// with a known scale, zeros and noise, held still in poses, turned and moved between them, in the
// scripted order or driven by the guided prompts. The same tool against darwin-sim is
// test_dxl_imu_calibrate.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "dxl_tool.hpp"
#include "imu_calibration.hpp"

namespace {

using namespace dxl_tool;
using Vec = std::array<double, 3>;

// Gravity in the CM730 channel frame (ACCEL_X right, ACCEL_Y forward, ACCEL_Z up) per pose.
const Vec kUpright{0, 0, 1}, kUpsideDown{0, 0, -1}, kOnBack{0, 1, 0}, kOnFront{0, -1, 0}, kLeftSide{1, 0, 0},
    kRightSide{-1, 0, 0};

// A unit with a known truth, moved through phases. A phase gives, at time u into it, the rate
// (dps, GYRO_X/Y/Z) and gravity's direction. Chapters: in guided mode each prompt moves on to the
// next chapter (the person arranges the robot while the tool waits for Enter); scripted plays them
// all in a row. After the last phase of a chapter the robot stays as it ended.
class Unit final : public imu::SampleSource {
 public:
  struct Phase {
    double duration;
    std::function<void(double u, Vec& rate, Vec& g)> at;
  };
  double scale = 0.896;  // dps per count
  Vec gyro_zero{512, 512, 512}, accel_zero{512, 512, 512}, per_g{128, 128, 128};
  double gyro_noise = 0.3, accel_noise = 0.3;  // counts, sd
  double period = 0.01;
  std::vector<std::vector<Phase>> chapters;

  imu::Sample next() override {
    imu::Sample s;
    s.t = t_;
    Vec rate{}, g = last_g_;
    const auto& ch = chapters[chapter_];
    double u = t_ - chapter_start_;
    bool inside = false;
    for (const auto& p : ch) {
      if (u < p.duration) {
        p.at(u, rate, g);
        inside = true;
        break;
      }
      u -= p.duration;
    }
    if (!inside) {
      if (!ch.empty()) ch.back().at(ch.back().duration, rate, g);
      rate = {};
      if (!guided && chapter_ + 1 < chapters.size()) next_chapter();
    }
    last_g_ = g;
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 3; ++i) {
      s.c[i] = clamp(std::lround(gyro_zero[i] + rate[i] / scale + gyro_noise * n(rng_)));
      s.c[3 + i] = clamp(std::lround(accel_zero[i] + per_g[i] * g[i] + accel_noise * n(rng_)));
    }
    t_ += period;
    return s;
  }
  void next_chapter() {
    if (chapter_ + 1 < chapters.size()) ++chapter_;
    chapter_start_ = t_;
  }
  bool guided = false;
  std::size_t chapter() const { return chapter_; }

 private:
  static int clamp(long v) { return static_cast<int>(std::clamp(v, 0L, 1023L)); }
  double t_ = 0.0;
  std::size_t chapter_ = 0;
  double chapter_start_ = 0.0;
  Vec last_g_ = kUpright;
  std::mt19937 rng_{7};
};

Unit::Phase still(const Vec& g, double duration = 2.0) {
  return {duration, [g](double, Vec& rate, Vec& out) {
            rate = {};
            out = g;
          }};
}
// From a to b over `duration` with a rate bump about x (something a gyro sees).
Unit::Phase move(const Vec& a, const Vec& b, double duration = 1.5) {
  return {duration, [a, b, duration](double u, Vec& rate, Vec& g) {
            const double s = 0.5 * (1 - std::cos(M_PI * u / duration));
            double norm = 0;
            for (int i = 0; i < 3; ++i) {
              g[i] = a[i] + s * (b[i] - a[i]);
              norm += g[i] * g[i];
            }
            for (auto& x : g) x /= std::sqrt(norm);
            rate = {90.0 * std::sin(M_PI * u / duration), 0, 0};
          }};
}
// angle_deg about the vertical (GYRO_Z), raised-cosine rate, upright.
Unit::Phase turn(double angle_deg, double duration = 5.0, int axis = 2) {
  return {duration, [angle_deg, duration, axis](double u, Vec& rate, Vec& g) {
            rate = {};
            rate[axis] = 2.0 * angle_deg / duration * 0.5 * (1 - std::cos(2 * M_PI * u / duration));
            g = kUpright;
          }};
}

// The calibration's chapters, one per step.
// Guided: the person holds still a while after Enter before turning (the tool says when).
std::vector<std::vector<Unit::Phase>> sequence(double ccw_deg = 360, double cw_deg = -360, double before_turn_s = 0.5) {
  return {
      {move(kUpright, kUpright, 1.0), still(kUpright)},
      {still(kUpright, before_turn_s), turn(ccw_deg), still(kUpright)},
      {still(kUpright, before_turn_s), turn(cw_deg), still(kUpright)},
      {move(kUpright, kUpsideDown), still(kUpsideDown)},
      {move(kUpsideDown, kOnBack), still(kOnBack)},
      {move(kOnBack, kOnFront), still(kOnFront)},
      {move(kOnFront, kLeftSide), still(kLeftSide)},
      {move(kLeftSide, kRightSide), still(kRightSide)},
  };
}

imu::Settings scripted() {
  imu::Settings s;
  s.guided = false;
  s.timeout_s = 10;
  return s;
}

// The Failure's message (and code) of a calibration that must fail.
Failure failure_of(Unit& unit, const imu::Settings& s, const imu::Ui& ui = {}) {
  try {
    imu::calibrate(unit, s, ui);
  } catch (const Failure& f) {
    return f;
  }
  ADD_FAILURE() << "the calibration succeeded";
  return {};
}

TEST(ImuCalibration, ScriptedRecoversTheScaleAndEveryZero) {
  Unit unit;
  unit.gyro_zero = {511.6, 512.3, 512.4};
  unit.accel_zero = {517, 509, 514};
  unit.per_g = {126.5, 129.0, 128.0};
  unit.chapters = sequence();
  std::vector<std::string> said;
  imu::Ui ui;
  ui.say = [&](const std::string& l) { said.push_back(l); };
  const imu::Result r = imu::calibrate(unit, scripted(), ui);
  EXPECT_NEAR(r.gyro_dps_per_count / 0.896, 1.0, 0.005);
  EXPECT_NEAR(r.ccw_dps_per_count / 0.896, 1.0, 0.02);
  EXPECT_NEAR(r.cw_dps_per_count / 0.896, 1.0, 0.02);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.accel_zero[i], unit.accel_zero[i], 0.2) << i;
    EXPECT_NEAR(r.accel_counts_per_g[i], unit.per_g[i], 0.3) << i;
    EXPECT_NEAR(r.gyro_zero[i], unit.gyro_zero[i], 0.15) << i;
  }
  EXPECT_EQ(r.accel_z_sign, 1);
  EXPECT_EQ(r.poses.size(), 8u);
  EXPECT_GE(said.size(), 16u);  // an instruction and a result per step
  // The YAML darwin-walk reads, and the keys it does not have yet as comments.
  const std::string y = imu::result_yaml(r, "test");
  EXPECT_NE(y.find("imu:\n  gyro_dps_per_count: 0.89"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  accel_z_sign: 1"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  accel_zero_counts: [51"), std::string::npos) << y;
  EXPECT_NE(imu::result_json(r, "x.yaml").find("\"gyro_dps_per_count\":0.89"), std::string::npos);
}

TEST(ImuCalibration, OppositeTurnsCancelAZeroErrorAtACoarseScale) {
  // 3.125 dps/count with almost no noise: at rest the gyro reads one constant count, so its zero
  // (512.4) is seen as 512; each turn alone is then off by several percent, the pair is not.
  Unit unit;
  unit.scale = 3.125;
  unit.gyro_noise = 0.05;
  unit.gyro_zero = {512, 512, 512.4};
  unit.chapters = sequence();
  const imu::Result r = imu::calibrate(unit, scripted(), {});
  EXPECT_NEAR(r.gyro_dps_per_count / 3.125, 1.0, 0.01);
  EXPECT_GT(std::abs(r.ccw_dps_per_count - r.cw_dps_per_count) / 3.125, 0.01);
  EXPECT_NE(imu::result_text(r).find("known only to about +-0.5 count"), std::string::npos);
}

TEST(ImuCalibration, NegativeAccelZIsTheSign) {
  Unit unit;
  unit.per_g = {128, 128, -128};  // ACCEL_Z reads ~384 upright
  unit.chapters = sequence();
  const imu::Result r = imu::calibrate(unit, scripted(), {});
  EXPECT_EQ(r.accel_z_sign, -1);
  EXPECT_NEAR(r.accel_counts_per_g[2], 128, 0.3);
  EXPECT_NE(imu::result_yaml(r, "t").find("accel_z_sign: -1"), std::string::npos);
}

TEST(ImuCalibration, GuidedWaitsForEnterAtEveryStep) {
  Unit unit;
  unit.guided = true;
  unit.chapters = sequence(360, -360, 2.5);
  // Chapter 0 plays before the first prompt; each Enter moves the robot on to the next step.
  std::vector<std::string> asked;
  bool first = true;
  imu::Ui ui;
  ui.ask = [&](const std::string& prompt) {
    asked.push_back(prompt);
    if (!first) unit.next_chapter();
    first = false;
    return true;
  };
  imu::Settings s = scripted();
  s.guided = true;
  const imu::Result r = imu::calibrate(unit, s, ui);
  ASSERT_EQ(asked.size(), 8u);
  EXPECT_NE(asked[0].find("upright"), std::string::npos) << asked[0];
  EXPECT_NE(asked[1].find("360 deg counter-clockwise"), std::string::npos) << asked[1];
  EXPECT_NE(asked[4].find("on its back"), std::string::npos) << asked[4];
  EXPECT_NEAR(r.gyro_dps_per_count / 0.896, 1.0, 0.005);
}

TEST(ImuCalibration, GuidedInputEndedIsAUsageError) {
  Unit unit;
  unit.chapters = sequence();
  imu::Ui ui;
  ui.ask = [](const std::string&) { return false; };
  imu::Settings s = scripted();
  s.guided = true;
  const Failure f = failure_of(unit, s, ui);
  EXPECT_EQ(f.code, kUsage);
  EXPECT_NE(f.message.find("--scripted"), std::string::npos) << f.message;
}

TEST(ImuCalibration, WrongDirectionSaturationTooSmallWrongAxisArePlainErrors) {
  {
    Unit unit;
    unit.chapters = sequence(-360, 360);  // clockwise first
    const Failure f = failure_of(unit, scripted());
    EXPECT_EQ(f.code, kCalibration);
    EXPECT_NE(f.message.find("step 2/8 (turn_ccw)"), std::string::npos) << f.message;
    EXPECT_NE(f.message.find("was it turned counter-clockwise?"), std::string::npos) << f.message;
  }
  {
    Unit unit;
    unit.scale = 0.2;  // 144 deg/s peak = 720 counts: beyond 511
    unit.chapters = sequence();
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("saturated"), std::string::npos) << f.message;
  }
  {
    Unit unit;
    unit.scale = 3.125;
    unit.chapters = sequence(90, -90);
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("turn too small"), std::string::npos) << f.message;
  }
  {
    Unit unit;
    auto seq = sequence();
    seq[1] = {still(kUpright, 0.5), turn(360, 5.0, 0), still(kUpright)};  // about GYRO_X
    unit.chapters = seq;
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("not about the vertical axis"), std::string::npos) << f.message;
  }
  {
    Unit unit;
    unit.chapters = sequence(360, -270);  // the second turn fell short
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("the two turns disagree"), std::string::npos) << f.message;
  }
}

TEST(ImuCalibration, WrongPoseAndNotStillArePlainErrors) {
  {
    Unit unit;
    auto seq = sequence();
    seq[4] = {move(kUpsideDown, kOnFront), still(kOnFront)};  // on its front where its back was asked
    unit.chapters = seq;
    const Failure f = failure_of(unit, scripted());
    EXPECT_EQ(f.code, kCalibration);
    EXPECT_NE(f.message.find("step 5/8 (on_back): the robot is not on its back: ACCEL_Y reads 384"), std::string::npos)
        << f.message;
  }
  {
    Unit unit;
    unit.gyro_noise = 3.0;  // a shaking hand
    unit.chapters = sequence();
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("step 1/8 (upright): the robot was not held still for 1.3 s within 10 s"), std::string::npos)
        << f.message;
  }
  {
    Unit unit;
    unit.chapters = {{still(kUpright, 3.0)}};  // never turned
    const Failure f = failure_of(unit, scripted());
    EXPECT_NE(f.message.find("step 2/8 (turn_ccw): no motion within 10 s"), std::string::npos) << f.message;
  }
}

TEST(ImuCalibration, AccelFitCorrectsPosesOffTheAxis) {
  // Every pose 8 deg off its axis, towards the next axis: the pair means alone would read the scale
  // 1 % low; the fit takes the off-axis share out.
  const Vec zero{515, 508, 511}, k{127, 130, -126};
  const double c = std::cos(8 * M_PI / 180), s = std::sin(8 * M_PI / 180);
  std::array<std::array<double, 3>, 6> m{};
  const std::array<Vec, 6> g = {Vec{0, s, c}, Vec{s, 0, -c}, Vec{0, c, s}, Vec{s, -c, 0}, Vec{c, 0, s}, Vec{-c, s, 0}};
  for (int p = 0; p < 6; ++p)
    for (int i = 0; i < 3; ++i) m[p][i] = zero[i] + k[i] * g[p][i];
  const imu::AccelFit f = imu::fit_accel(m);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.zero[i], zero[i], 0.05) << i;
    EXPECT_NEAR(f.counts_per_g[i], k[i], 0.05) << i;
  }
}

TEST(ImuCalibration, TurnIntegralSubtractsTheInterpolatedZero) {
  // 100 samples at 10 ms: still at 512 -> turn of +10 counts for 0.5 s -> still at 514 (drift).
  std::vector<imu::Sample> x;
  for (int k = 0; k < 300; ++k) {
    imu::Sample s;
    s.t = 0.01 * k;
    const double zero = 512 + 2.0 * std::clamp((s.t - 0.5) / 2.0, 0.0, 1.0);
    s.c = {512, 512, static_cast<int>(std::lround(zero + (s.t >= 1.25 && s.t < 1.75 ? 10 : 0))), 512, 512, 640};
    x.push_back(s);
  }
  const imu::Window before = imu::window_stats(x, 0, 50), after = imu::window_stats(x, 250, 299);
  const imu::Turn t = imu::integrate_turn(x, before, after);
  EXPECT_NEAR(t.integral[2], 5.0, 0.3);  // 10 counts * 0.5 s, the drifting zero taken out
  EXPECT_NEAR(t.peak, 10.0, 1.0);
  EXPECT_EQ(t.saturated_samples, 0);
}

}  // namespace
