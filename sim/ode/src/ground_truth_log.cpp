#include "darwin/sim/ode/ground_truth_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

namespace darwin::sim::ode {

std::unique_ptr<GroundTruthLog> GroundTruthLog::open(const std::string& path, const RobotModel& model, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    if (error) *error = path + ": cannot open for writing: " + std::strerror(errno);
    return nullptr;
  }
  std::fputs("t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y,com_z,cop_x,cop_y,force_l,force_r,push_fx,push_fy,push_fz,"
             "cop_lx,cop_ly,cop_rx,cop_ry,fallen,sole_lx,sole_ly,sole_lyaw,sole_rx,sole_ry,sole_ryaw",
             f);
  for (const auto& s : model.servos) std::fprintf(f, ",q_%s", s.name.empty() ? s.joint.c_str() : s.name.c_str());
  for (const auto& s : model.servos) std::fprintf(f, ",tau_%s", s.name.empty() ? s.joint.c_str() : s.name.c_str());
  std::fputs(",event\n", f);
  std::fflush(f);
  return std::unique_ptr<GroundTruthLog>(new GroundTruthLog(f));
}

GroundTruthLog::~GroundTruthLog() {
  if (file_) std::fclose(file_);
}

bool GroundTruthLog::write(const OdePlant& plant) {
  const GroundTruth g = plant.ground_truth();
  const double nan = std::nan("");
  const int L = static_cast<int>(Foot::Left), R = static_cast<int>(Foot::Right);
  std::fprintf(file_, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f,%d",
               g.time_s, g.base_position.x(), g.base_position.y(), g.base_position.z(), g.roll, g.pitch, g.yaw, g.com.x(),
               g.com.y(), g.com.z(), g.cop_valid ? g.cop.x() : nan, g.cop_valid ? g.cop.y() : nan, g.foot_force_n[L],
               g.foot_force_n[R], g.push_force.x(), g.push_force.y(), g.push_force.z(),
               g.foot_cop_valid[L] ? g.foot_cop[L].x() : nan, g.foot_cop_valid[L] ? g.foot_cop[L].y() : nan,
               g.foot_cop_valid[R] ? g.foot_cop[R].x() : nan, g.foot_cop_valid[R] ? g.foot_cop[R].y() : nan,
               g.fallen ? 1 : 0);
  for (const int f : {L, R})
    std::fprintf(file_, ",%.6f,%.6f,%.6f", g.sole_position[f].x(), g.sole_position[f].y(), g.sole_yaw[f]);
  for (double q : g.joint_angles) std::fprintf(file_, ",%.6f", q);
  for (double t : g.joint_torques) std::fprintf(file_, ",%.5f", t);
  std::string ev;
  const auto& events = plant.events();
  for (; events_written_ < events.size(); ++events_written_) {
    if (!ev.empty()) ev += ';';
    ev += events[events_written_].kind;
  }
  std::fprintf(file_, ",%s\n", ev.c_str());
  ++rows_;
  return std::fflush(file_) == 0 && !std::ferror(file_);
}

}  // namespace darwin::sim::ode
