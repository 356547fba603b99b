#include "darwin/controller/lipm.hpp"

#include <cmath>

namespace darwin::controller {

Result<LipmAnalytic> LipmAnalytic::create(double z, double g) {
  if (!std::isfinite(z) || z <= 0.0) return Error{"LIPM: com_height must be positive"};
  if (!std::isfinite(g) || g <= 0.0) return Error{"LIPM: gravity must be positive"};
  LipmAnalytic l;
  l.tc_ = std::sqrt(z / g);
  return l;
}

LipmAxisState LipmAnalytic::propagate(const LipmAxisState& s, double p, double t) const {
  return propagate_linear(s, p, p, t);
}

LipmAxisState LipmAnalytic::propagate_linear(const LipmAxisState& s, double p0, double p1,
                                             double t) const {
  if (t <= 0.0) return s;
  const double m = (p1 - p0) / t;  // ZMP rate
  const double c = std::cosh(t / tc_), sh = std::sinh(t / tc_);
  // Homogeneous part on the deviation from the particular solution p0 + m t.
  const double dx = s.position - p0, dv = s.velocity - m;
  return {dx * c + tc_ * dv * sh + p1, dx * sh / tc_ + dv * c + m};
}

LipmAxisState LipmAnalytic::propagate(const LipmAxisState& s,
                                      std::span<const ZmpSegment> segs) const {
  LipmAxisState out = s;
  for (const auto& g : segs) out = propagate_linear(out, g.zmp_start, g.zmp_end, g.duration);
  return out;
}

}  // namespace darwin::controller
