#pragma once
// Analytic linear inverted pendulum (paper eq. 4-5): for a ZMP p held constant over t,
//   x(t) = (x0 - p) cosh(t/Tc) + Tc xdot0 sinh(t/Tc) + p,   Tc = sqrt(z_c / g).
// Independent of the preview controller, used to cross-check the COM it produces.
#include <span>

#include "darwin/controller/result.hpp"

namespace darwin::controller {

struct LipmAxisState {
  double position = 0;
  double velocity = 0;
};

// One piece of a piecewise ZMP: constant (start == end) or linear from start to end.
struct ZmpSegment {
  double duration = 0;
  double zmp_start = 0;
  double zmp_end = 0;
};

class LipmAnalytic {
 public:
  static Result<LipmAnalytic> create(double com_height, double gravity = 9.81);

  double time_constant() const { return tc_; }

  // Constant ZMP p over duration t (eq. 4 with the integrals done in closed form).
  LipmAxisState propagate(const LipmAxisState& s, double zmp, double t) const;
  // ZMP moving linearly from p0 to p1 over duration t: the particular solution is p itself.
  LipmAxisState propagate_linear(const LipmAxisState& s, double p0, double p1, double t) const;
  // Chain of segments, applied in order.
  LipmAxisState propagate(const LipmAxisState& s, std::span<const ZmpSegment> segments) const;

  // xddot = (x - p) g / z_c
  double acceleration(double position, double zmp) const { return (position - zmp) / (tc_ * tc_); }

 private:
  double tc_ = 0;
};

}  // namespace darwin::controller
