#pragma once
// ZMP reference (paper eq. 6, read as in docs/paper-notes.md): piecewise constant at
// the stance foot's centre shifted laterally by delta (epsilon = +1 left, -1 right, so delta > 0
// moves it towards the other foot), moved between the feet during double support, and moved from
// the midpoint between the feet to the first stance foot during the initial shift S_0.
#include <Eigen/Core>
#include <span>
#include <string>

#include "darwin/controller/footstep_planner.hpp"

namespace darwin::controller {

enum class ZmpTransition { Linear, Smooth };  // Smooth: cubic with zero rate at both ends

struct ZmpReferenceParams {
  // delta, inward (> 0) or outward (< 0), in the foot frame. 0: under the ankle axis, which is
  // already 11 mm inside the sole box centre (darwin-op-model.md 6.1).
  double inward_shift = 0.0;
  ZmpTransition transition = ZmpTransition::Linear;
};
std::string validate(const ZmpReferenceParams& p);

// Target ZMP point of a support: the shifted foot centre, or the plain midpoint for Both.
Eigen::Vector2d support_point(Support s, const Pose2D& left, const Pose2D& right,
                              const ZmpReferenceParams& p);

Eigen::Vector2d zmp_reference(const GaitSample& g, const ZmpReferenceParams& p);

// x[j], y[j] = p_ref(t0 + j dt) for j < min(x.size(), y.size()). Returns false if any sample
// fell beyond the planned steps (values there hold the last stance).
bool sample_zmp_reference(const FootstepPlanner& planner, const ZmpReferenceParams& p, double t0,
                          double dt, std::span<double> x, std::span<double> y);

}  // namespace darwin::controller
