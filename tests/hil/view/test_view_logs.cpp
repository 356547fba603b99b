// darwin-view's log reading (hil/view/src/log_table.cpp) and its servo map, in-process: the columns it
// keeps, each kind of bad input named in one line, a file followed while it grows, replaced, cut back.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "darwin/view/log_table.hpp"
#include "darwin/view/servo_map.hpp"

namespace fs = std::filesystem;
using namespace darwin::view;

namespace {

std::string truth_header() {
  std::string h =
      "t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y,com_z,cop_x,cop_y,force_l,force_r,push_fx,push_fy,push_fz,"
      "cop_lx,cop_ly,cop_rx,cop_ry,fallen,sole_lx,sole_ly,sole_lz,sole_lyaw,sole_lroll,sole_lpitch,"
      "sole_rx,sole_ry,sole_rz,sole_ryaw,sole_rroll,sole_rpitch";
  for (const auto& s : kServoJoints) h += ",q_" + std::string(s.servo);
  for (const auto& s : kServoJoints) h += ",tau_" + std::string(s.servo);
  return h + ",event";
}

// A row like darwin-sim's: t, then 33 values, 20 angles (0.01 * id), 20 torques, the event.
std::string truth_row(double t, const std::string& event = "") {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", t);
  std::string r = buf;
  for (int i = 1; i <= 33; ++i) {
    r += ',';
    r += i == 10 ? std::string("nan") : std::to_string(i * 0.5);
  }
  for (const auto& s : kServoJoints) {
    r += ',';
    r += std::to_string(0.01 * s.id);
  }
  for (int i = 0; i < 20; ++i) r += ",0.1";
  r += ',';
  return r + event;
}

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/test_view_logs_XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name, const std::string& text) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string path(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::size_t column(LogKind kind, const std::string& name) {
  const auto& c = schema(kind).columns;
  return static_cast<std::size_t>(std::find(c.begin(), c.end(), name) - c.begin());
}

}  // namespace

TEST(ViewServoMap, MatchesTheServoFileSimOdeLoads) {
  const YAML::Node servos = YAML::LoadFile(std::string(DARWIN_ASSETS_DIR) + "/darwin-op-servos.yaml")["servos"];
  ASSERT_EQ(servos.size(), kServoJoints.size());
  for (std::size_t i = 0; i < kServoJoints.size(); ++i) {
    const auto& s = kServoJoints[i];
    EXPECT_EQ(servos[i]["id"].as<int>(), s.id);
    EXPECT_EQ(servos[i]["name"].as<std::string>(), s.servo);
    EXPECT_EQ(servos[i]["joint"].as<std::string>(), s.joint);
    EXPECT_EQ(servos[i]["sign"] ? servos[i]["sign"].as<double>() : 1.0, s.sign) << s.servo;
    EXPECT_EQ(servos[i]["offset_rad"] ? servos[i]["offset_rad"].as<double>() : 0.0, s.offset_rad) << s.servo;
  }
}

TEST(ViewServoMap, EveryJointIsInTheUrdf) {
  std::ifstream in(std::string(DARWIN_ASSETS_DIR) + "/darwin-op.urdf");
  const std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& s : kServoJoints)
    EXPECT_NE(urdf.find("<joint name=\"" + std::string(s.joint) + "\" type=\"revolute\""), std::string::npos) << s.joint;
}

TEST(ViewLogs, ReadsAGroundTruthLogWithItsEvents) {
  TempDir d;
  const auto p = d.file("truth.csv", truth_header() + "\n" + truth_row(0.01) + "\n" + truth_row(0.02, "push_start;fall") + "\n");
  LogFollower f(p, LogKind::Truth);
  const auto r = f.poll();
  EXPECT_TRUE(r.problem.empty()) << r.problem;
  EXPECT_TRUE(r.header_now);
  ASSERT_EQ(r.rows.rows, 2u);
  const std::size_t w = truth_schema().columns.size();
  ASSERT_EQ(r.rows.values.size(), 2 * w);
  EXPECT_DOUBLE_EQ(r.rows.values[w + column(LogKind::Truth, "t")], 0.02);
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Truth, "base_x")], 0.5);
  EXPECT_TRUE(std::isnan(r.rows.values[column(LogKind::Truth, "cop_x")]));  // "nan" in the file
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Truth, "q_HEAD_TILT")], 0.20);
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Truth, "q_R_SHOULDER_PITCH")], 0.01);
  ASSERT_EQ(r.rows.events.size(), 2u);
  EXPECT_EQ(r.rows.events[1].kind, "fall");
  EXPECT_DOUBLE_EQ(r.rows.events[1].t, 0.02);
  EXPECT_EQ(f.finish(), "");
}

TEST(ViewLogs, AMissingFileIsOneLine) {
  LogFollower f("/nonexistent/truth.csv", LogKind::Truth);
  f.poll();
  EXPECT_EQ(f.state(), LogFollower::State::Missing);
  EXPECT_EQ(f.finish(), "/nonexistent/truth.csv: cannot open: No such file or directory");
}

TEST(ViewLogs, ATruncatedLogKeepsItsCompleteRowsAndSaysWhere) {
  TempDir d;
  std::string row = truth_row(0.02);
  const auto p = d.file("truth.csv", truth_header() + "\n" + truth_row(0.01) + "\n" + row.substr(0, 40));
  LogFollower f(p, LogKind::Truth);
  const auto r = f.poll();
  EXPECT_EQ(r.rows.rows, 1u);
  const std::string m = f.finish();
  EXPECT_NE(m.find(p + ":3: the last row is cut off"), std::string::npos) << m;
  EXPECT_NE(m.find("the log is truncated; showing the 1 complete rows (to t = 0.01 s)"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos);
}

TEST(ViewLogs, ALogWithoutJointColumnsIsRefused) {
  TempDir d;
  std::string header = "t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y";
  const auto p = d.file("truth.csv", header + "\n0.01,0,0,0.3,0,0,0,0,0\n");
  LogFollower f(p, LogKind::Truth);
  const auto r = f.poll();
  EXPECT_EQ(f.state(), LogFollower::State::Failed);
  EXPECT_EQ(r.rows.rows, 0u);
  EXPECT_NE(r.problem.find(p + ":1: no joint angle columns (q_R_SHOULDER_PITCH ... q_HEAD_TILT)"), std::string::npos) << r.problem;
  EXPECT_EQ(f.finish(), r.problem);
}

TEST(ViewLogs, SomeJointColumnsMissingAreNamed) {
  HeaderMap map;
  std::string error;
  std::string h = truth_header();
  for (const char* gone : {",q_R_KNEE", ",q_L_KNEE"}) h.erase(h.find(gone), std::strlen(gone));
  EXPECT_FALSE(map_header(h, LogKind::Truth, map, error));
  EXPECT_EQ(error, "joint angle columns missing: q_R_KNEE, q_L_KNEE (the robot's pose cannot be drawn)");
}

TEST(ViewLogs, TheTwoLogsMixedUpAreRecognised) {
  HeaderMap map;
  std::string error;
  EXPECT_FALSE(map_header("t,zmp_ref_x,zmp_ref_y,com_ref_x,com_ref_y,t_run,foot_l_x", LogKind::Truth, map, error));
  EXPECT_NE(error.find("this is a darwin-walk log, not darwin-sim's ground truth"), std::string::npos) << error;
  EXPECT_FALSE(map_header(truth_header(), LogKind::Walk, map, error));
  EXPECT_NE(error.find("this is darwin-sim's ground truth, not a darwin-walk log"), std::string::npos) << error;
  EXPECT_FALSE(map_header("0.01,0.2,0.3", LogKind::Truth, map, error));
  EXPECT_NE(error.find("the first line is data"), std::string::npos) << error;
}

TEST(ViewLogs, EmptyFileAndHeaderOnly) {
  TempDir d;
  LogFollower empty(d.file("a.csv", ""), LogKind::Truth);
  empty.poll();
  EXPECT_NE(empty.finish().find("empty file, no header line"), std::string::npos);
  LogFollower header_only(d.file("b.csv", truth_header() + "\n"), LogKind::Truth);
  header_only.poll();
  EXPECT_NE(header_only.finish().find("no rows after the header"), std::string::npos);
}

TEST(ViewLogs, ABadCellStopsAtItsRowAndKeepsTheRowsBefore) {
  TempDir d;
  std::string bad = truth_row(0.02);
  bad.replace(bad.find(",0.500000,"), 10, ",x1y,");
  const auto p = d.file("truth.csv", truth_header() + "\n" + truth_row(0.01) + "\n" + bad + "\n" + truth_row(0.03) + "\n");
  LogFollower f(p, LogKind::Truth);
  const auto r = f.poll();
  EXPECT_EQ(r.rows.rows, 1u);
  EXPECT_EQ(r.problem, p + ":3: cell 2: 'x1y' is not a number; showing the 1 rows before it (to t = 0.01 s)");
}

TEST(ViewLogs, FollowsAGrowingFileRowByRowAndStartsOverWhenItIsReplaced) {
  TempDir d;
  const std::string p = d.path("live.csv");
  LogFollower f(p, LogKind::Truth);
  EXPECT_EQ(f.poll().rows.rows, 0u);
  EXPECT_EQ(f.state(), LogFollower::State::Missing);
  std::FILE* out = std::fopen(p.c_str(), "w");
  const std::string header = truth_header() + "\n";
  std::fwrite(header.data(), 1, 20, out);  // half a header
  std::fflush(out);
  EXPECT_EQ(f.poll().rows.rows, 0u);
  EXPECT_EQ(f.state(), LogFollower::State::NoHeader);
  std::fputs(header.c_str() + 20, out);
  const std::string row1 = truth_row(0.01) + "\n";
  std::fwrite(row1.data(), 1, 50, out);  // a row being written
  std::fflush(out);
  auto r = f.poll();
  EXPECT_TRUE(r.header_now);
  EXPECT_EQ(r.rows.rows, 0u);
  std::fputs(row1.c_str() + 50, out);
  std::fputs((truth_row(0.02) + "\n").c_str(), out);
  std::fflush(out);
  r = f.poll();
  EXPECT_EQ(r.rows.rows, 2u);
  EXPECT_DOUBLE_EQ(f.last_t(), 0.02);
  std::fclose(out);

  // A new run writes the same path (darwin-sim opens it with "w": cut back to zero, then written).
  out = std::fopen(p.c_str(), "w");
  std::fputs((header + truth_row(0.01) + "\n").c_str(), out);
  std::fclose(out);
  r = f.poll();
  EXPECT_TRUE(r.restarted);
  EXPECT_EQ(r.rows.rows, 1u);
  EXPECT_EQ(f.rows(), 1u);

  // Replaced by another file (renamed over it).
  d.file("other.csv", header + truth_row(0.01) + "\n" + truth_row(0.02) + "\n" + truth_row(0.03) + "\n");
  fs::rename(d.path("other.csv"), p);
  r = f.poll();
  EXPECT_TRUE(r.restarted);
  EXPECT_EQ(r.rows.rows, 3u);
}

TEST(ViewLogs, ReadsADarwinWalkLog) {
  TempDir d;
  const auto p = d.file("walk.csv",
                        "t,zmp_ref_x,zmp_ref_y,com_ref_x,com_ref_y,phase,t_run,foot_l_x,foot_l_y,foot_l_z,foot_l_yaw,"
                        "foot_r_x,foot_r_y,foot_r_z,foot_r_yaw,com_est_x\n"
                        "0.5,0.01,0.02,0.03,0.04,1,0.01,0,0.042,0,0,0,-0.042,0,0,0.005\n");
  LogFollower f(p, LogKind::Walk);
  const auto r = f.poll();
  ASSERT_TRUE(r.problem.empty()) << r.problem;
  ASSERT_EQ(r.rows.rows, 1u);
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Walk, "t_run")], 0.01);
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Walk, "zmp_ref_y")], 0.02);
  EXPECT_DOUBLE_EQ(r.rows.values[column(LogKind::Walk, "foot_r_y")], -0.042);
  EXPECT_TRUE(std::isnan(r.rows.values[column(LogKind::Walk, "com_est_y")]));  // optional, absent
}
