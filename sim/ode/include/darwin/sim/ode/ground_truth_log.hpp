#pragma once
// Ground-truth CSV: one row per write() (darwin-sim calls it once per control period), flushed per row.
// Columns: t, base_x, base_y, base_z, roll, pitch, yaw, com_x, com_y, com_z, cop_x, cop_y, force_l,
// force_r, push_fx, push_fy, push_fz, cop_lx, cop_ly, cop_rx, cop_ry, fallen, sole_lx, sole_ly,
// sole_lz, sole_lyaw, sole_lroll, sole_lpitch, sole_rx, ... sole_rpitch (sole bottom centres and
// orientations), then q_<NAME> for the 20 servos
// in ID order (true servo angle, rad), tau_<NAME> (servo output torque, N*m), then `event` (events since
// the previous row, ';'-joined).
// World frame, SI, rad; a CoP with no load is written as "nan".
#include <cstdio>
#include <memory>
#include <string>

#include "darwin/sim/ode/ode_plant.hpp"

namespace darwin::sim::ode {

class GroundTruthLog {
 public:
  static std::unique_ptr<GroundTruthLog> open(const std::string& path, const RobotModel& model, std::string* error);
  ~GroundTruthLog();
  GroundTruthLog(const GroundTruthLog&) = delete;
  GroundTruthLog& operator=(const GroundTruthLog&) = delete;

  // Appends one row for the plant's present state. Returns false if the write failed.
  bool write(const OdePlant& plant);
  std::size_t rows() const { return rows_; }

 private:
  explicit GroundTruthLog(std::FILE* f) : file_(f) {}
  std::FILE* file_ = nullptr;
  std::size_t rows_ = 0;
  std::size_t events_written_ = 0;
  std::string row_;  // reused: no allocation per row once it has grown
};

}  // namespace darwin::sim::ode
