#include "darwin/controller/zmp_reference.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {

std::string validate(const ZmpReferenceParams& p) {
  if (!std::isfinite(p.inward_shift) || std::abs(p.inward_shift) > 0.1)
    return "zmp reference: inward_shift must be finite and within +-0.1 m";
  return {};
}

Eigen::Vector2d support_point(Support s, const Pose2D& left, const Pose2D& right,
                              const ZmpReferenceParams& p) {
  auto shifted = [&p](const Pose2D& f, Foot side) {
    // eq. 6: p = C - epsilon * delta * j, j the foot's lateral axis
    const Pose2D q = f.compose({0, -side_sign(side) * p.inward_shift, 0});
    return Eigen::Vector2d(q.x, q.y);
  };
  switch (s) {
    case Support::Left: return shifted(left, Foot::Left);
    case Support::Right: return shifted(right, Foot::Right);
    case Support::Both: break;
  }
  return {(left.x + right.x) / 2, (left.y + right.y) / 2};
}

Eigen::Vector2d zmp_reference(const GaitSample& g, const ZmpReferenceParams& p) {
  const Eigen::Vector2d a = support_point(g.from, g.left, g.right, p);
  if (g.phase != GaitPhase::DoubleSupport || g.from == g.to) return a;
  const Eigen::Vector2d b = support_point(g.to, g.left, g.right, p);
  double s = std::clamp(g.fraction(), 0.0, 1.0);
  if (p.transition == ZmpTransition::Smooth) s = s * s * (3 - 2 * s);
  return a + s * (b - a);
}

bool sample_zmp_reference(const FootstepPlanner& planner, const ZmpReferenceParams& p, double t0,
                          double dt, std::span<double> x, std::span<double> y) {
  const std::size_t n = std::min(x.size(), y.size());
  std::size_t hint = 0;
  bool ok = true;
  for (std::size_t j = 0; j < n; ++j) {
    const GaitSample g = planner.sample(t0 + static_cast<double>(j) * dt, &hint);
    ok = ok && !g.beyond_plan;
    const Eigen::Vector2d z = zmp_reference(g, p);
    x[j] = z.x();
    y[j] = z.y();
  }
  return ok;
}

}  // namespace darwin::controller
