#pragma once
// Shared test helpers: ZMP references from the planner, and running the preview controller on
// its own (ideal) cart-table model.
#include <vector>

#include "darwin/controller/footstep_planner.hpp"
#include "darwin/controller/preview_control.hpp"
#include "darwin/controller/zmp_reference.hpp"

namespace darwin::controller::test {

struct Reference {
  std::vector<double> x, y;
};

// ZMP reference sampled every dt from t = 0 for `duration` s, walking `cmd` from t = 0 and
// stopping at `stop_at`; `extra` samples of standing are appended so the preview has a future.
inline Reference walking_reference(const FootstepPlannerParams& pp, const ZmpReferenceParams& zp,
                                   const WalkCommand& cmd, double stop_at, double duration,
                                   double dt) {
  auto planner = FootstepPlanner::create(pp);
  Reference r;
  const int n = static_cast<int>(duration / dt + 0.5);
  WalkCommand stop = cmd;
  stop.walk = false;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    planner->update(t, t < stop_at ? cmd : stop);
    const Eigen::Vector2d z = zmp_reference(planner->sample(t), zp);
    r.x.push_back(z.x());
    r.y.push_back(z.y());
  }
  return r;
}

struct AxisRun {
  std::vector<double> zmp, pos, vel, acc, jerk;
};

// Preview control on the ideal model along a reference; the last N samples are held.
inline AxisRun run_axis(const PreviewController& pc, const std::vector<double>& ref,
                        double u_s = 0.0) {
  const std::size_t N = static_cast<std::size_t>(pc.horizon_steps());
  std::vector<double> padded = ref;
  padded.insert(padded.end(), N + 1, ref.back());
  PreviewAxisState s = pc.rest_state(ref.front());
  AxisRun out;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    out.pos.push_back(s.x(0));
    out.vel.push_back(s.x(1));
    out.acc.push_back(s.x(2));
    auto st = pc.step(s, std::span<const double>(padded).subspan(k, N + 1), u_s);
    out.zmp.push_back(st->zmp);
    out.jerk.push_back(st->jerk);
  }
  return out;
}

}  // namespace darwin::controller::test
