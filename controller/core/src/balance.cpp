#include "darwin/controller/balance.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace darwin::controller {

std::string validate(const BalanceParams& p) {
  for (const BalanceGains* g : {&p.hip_roll, &p.ankle_roll, &p.hip_pitch, &p.knee, &p.ankle_pitch, &p.swing_hip_roll})
    if (!std::isfinite(g->angle) || !std::isfinite(g->rate) || std::abs(g->angle) > 10 || std::abs(g->rate) > 10)
      return "balance: gains must be finite and within +-10";
  if (!std::isfinite(p.max_offset) || p.max_offset < 0) return "balance: max_offset must be >= 0";
  return {};
}

BalanceOffsets balance_offsets(const TrunkAttitude& a, const BalanceParams& p, double load_left) {
  auto term = [&](const BalanceGains& g, double err, double rate) {
    return std::clamp(g.angle * err + g.rate * rate, -p.max_offset, p.max_offset);
  };
  const double er = a.roll - a.planned_roll, ep = a.pitch - a.planned_pitch;
  BalanceOffsets o;
  const double hr = term(p.hip_roll, er, a.roll_rate), ar = term(p.ankle_roll, er, a.roll_rate);
  const double hp = term(p.hip_pitch, ep, a.pitch_rate), kn = term(p.knee, ep, a.pitch_rate),
               ap = term(p.ankle_pitch, ep, a.pitch_rate);
  const double sw = term(p.swing_hip_roll, er, a.roll_rate);
  const double load_l = std::clamp(load_left, 0.0, 1.0);
  const double wl = p.stance_only ? std::clamp(load_left, 0.0, 1.0) : 1.0;
  const double wr = p.stance_only ? 1.0 - std::clamp(load_left, 0.0, 1.0) : 1.0;
  for (auto [q, w, swing] : {std::tuple{&o.left, wl, 1.0 - load_l}, std::tuple{&o.right, wr, load_l}}) {
    (*q)[static_cast<int>(LegJoint::HipRoll)] = std::clamp(w * hr - swing * sw, -p.max_offset, p.max_offset);
    (*q)[static_cast<int>(LegJoint::AnkleRoll)] = w * ar;
    (*q)[static_cast<int>(LegJoint::HipPitch)] = hp;
    (*q)[static_cast<int>(LegJoint::Knee)] = kn;
    (*q)[static_cast<int>(LegJoint::AnklePitch)] = ap;
  }
  return o;
}

}  // namespace darwin::controller
