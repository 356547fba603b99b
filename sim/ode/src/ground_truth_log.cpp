#include "darwin/sim/ode/ground_truth_log.hpp"

#include <cerrno>
#include <charconv>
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
             "cop_lx,cop_ly,cop_rx,cop_ry,fallen,sole_lx,sole_ly,sole_lz,sole_lyaw,sole_lroll,sole_lpitch,"
             "sole_rx,sole_ry,sole_rz,sole_ryaw,sole_rroll,sole_rpitch",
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

namespace {
// Appends ",<value>" in fixed notation: std::to_chars gives exactly printf's "%.*f" (NaN as "nan"), at
// a fraction of the cost of 80 fprintf calls per row.
void append(std::string& row, double v, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  row += ',';
  row.append(buf, r.ec == std::errc() ? r.ptr : buf);
}
}  // namespace

bool GroundTruthLog::write(const OdePlant& plant) {
  const GroundTruth g = plant.ground_truth();
  const double nan = std::nan("");
  const int L = static_cast<int>(Foot::Left), R = static_cast<int>(Foot::Right);
  std::string& row = row_;
  row.clear();
  append(row, g.time_s, 4);
  for (double v : {g.base_position.x(), g.base_position.y(), g.base_position.z(), g.roll, g.pitch, g.yaw, g.com.x(),
                   g.com.y(), g.com.z(), g.cop_valid ? g.cop.x() : nan, g.cop_valid ? g.cop.y() : nan})
    append(row, v, 6);
  for (double v : {g.foot_force_n[L], g.foot_force_n[R], g.push_force.x(), g.push_force.y(), g.push_force.z()}) append(row, v, 4);
  for (const int f : {L, R}) {
    append(row, g.foot_cop_valid[f] ? g.foot_cop[f].x() : nan, 6);
    append(row, g.foot_cop_valid[f] ? g.foot_cop[f].y() : nan, 6);
  }
  row += g.fallen ? ",1" : ",0";
  for (const int f : {L, R})
    for (double v : {g.sole_position[f].x(), g.sole_position[f].y(), g.sole_position[f].z(), g.sole_yaw[f], g.sole_roll[f],
                     g.sole_pitch[f]})
      append(row, v, 6);
  for (double q : g.joint_angles) append(row, q, 6);
  for (double t : g.joint_torques) append(row, t, 5);
  row += ',';
  const auto& events = plant.events();
  for (bool first = true; events_written_ < events.size(); ++events_written_, first = false) {
    if (!first) row += ';';
    row += events[events_written_].kind;
  }
  row += '\n';
  ++rows_;
  // row starts with the separator of the first column
  return std::fwrite(row.data() + 1, 1, row.size() - 1, file_) == row.size() - 1 && std::fflush(file_) == 0 &&
         !std::ferror(file_);
}

}  // namespace darwin::sim::ode
