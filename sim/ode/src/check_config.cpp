#include "check_config.hpp"

namespace darwin::sim::ode {

std::string check_config(const OdePlantConfig& c) {
  auto bad = [](const std::string& name, const std::string& rule) { return "OdePlantConfig." + name + " " + rule; };
  if (!(c.step_s > 0.0 && c.step_s <= 0.02)) return bad("step_s", "must be in (0, 0.02] s");
  if (c.quickstep_iterations < 1 || c.quickstep_iterations > 1000) return bad("quickstep_iterations", "must be 1..1000");
  if (c.threads < 1 || c.threads > 16) return bad("threads", "must be 1..16");
  if (!(c.quickstep_sor > 0.0 && c.quickstep_sor < 2.0)) return bad("quickstep_sor", "must be in (0, 2)");
  if (!(c.world_erp >= 0.0 && c.world_erp <= 1.0)) return bad("world_erp", "must be in [0, 1]");
  if (!(c.world_cfm >= 0.0)) return bad("world_cfm", "must be >= 0");
  if (!(c.gravity >= 0.0)) return bad("gravity", "must be >= 0");
  const auto& k = c.contact;
  if (!(k.mu >= 0.0)) return bad("contact.mu", "must be >= 0");
  if (!(k.soft_erp >= 0.0 && k.soft_erp <= 1.0)) return bad("contact.soft_erp", "must be in [0, 1]");
  if (!(k.soft_cfm >= 0.0)) return bad("contact.soft_cfm", "must be >= 0");
  if (!(k.surface_layer >= 0.0 && k.surface_layer < 0.01)) return bad("contact.surface_layer", "must be in [0, 0.01) m");
  if (!(k.max_correcting_vel > 0.0)) return bad("contact.max_correcting_vel", "must be > 0");
  if (!(k.bounce >= 0.0 && k.bounce <= 1.0)) return bad("contact.bounce", "must be in [0, 1]");
  if (k.max_contacts_per_pair < 1 || k.max_contacts_per_pair > 16) return bad("contact.max_contacts_per_pair", "must be 1..16");
  if (k.self_collision_min_tree_distance < 1) return bad("contact.self_collision_min_tree_distance", "must be >= 1");
  const auto& s = c.servo;
  if (!(s.gear_ratio > 0.0)) return bad("servo.gear_ratio", "must be > 0");
  if (!(s.motor_kt > 0.0)) return bad("servo.motor_kt", "must be > 0");
  if (!(s.motor_resistance > 0.0)) return bad("servo.motor_resistance", "must be > 0");
  if (!(s.gear_efficiency > 0.0 && s.gear_efficiency <= 1.0)) return bad("servo.gear_efficiency", "must be in (0, 1]");
  if (!(s.max_duty > 0.0 && s.max_duty <= 1.0)) return bad("servo.max_duty", "must be in (0, 1]");
  if (!(s.armature >= 0.0)) return bad("servo.armature", "must be >= 0");
  // The servo torque is explicit (mx28.hpp): its back-EMF damping is stable only on the armature.
  if (s.armature_mode == ArmatureMode::None || !(s.back_emf_damping() * c.step_s < s.armature))
    return bad("servo.armature", "must be on the joints (armature_mode ChildInertia) and > back-EMF damping * step_s "
                                 "(the explicit servo drive is unstable without it)");
  if (!(s.coulomb_friction >= 0.0)) return bad("servo.coulomb_friction", "must be >= 0");
  if (!(s.viscous_friction >= 0.0)) return bad("servo.viscous_friction", "must be >= 0");
  if (!(s.backlash_rad >= 0.0 && s.backlash_rad < 0.2)) return bad("servo.backlash_rad", "must be in [0, 0.2) rad");
  if (s.encoder_counts < 0) return bad("servo.encoder_counts", "must be >= 0");
  if (!(s.integral_limit_duty > 0.0)) return bad("servo.integral_limit_duty", "must be > 0");
  if (!(c.supply_voltage_v >= 5.0 && c.supply_voltage_v <= 16.0)) return bad("supply_voltage_v", "must be in [5, 16] V");
  const auto& i = c.imu;
  const double nyquist = 0.5 / c.step_s;
  if (!(i.accel_noise_std_mps2 >= 0.0)) return bad("imu.accel_noise_std_mps2", "must be >= 0");
  if (!(i.gyro_noise_std_rad_s >= 0.0)) return bad("imu.gyro_noise_std_rad_s", "must be >= 0");
  if (!(i.accel_lowpass_hz >= 0.0 && i.accel_lowpass_hz < nyquist)) return bad("imu.accel_lowpass_hz", "must be in [0, 1/(2*step_s))");
  if (!(i.gyro_lowpass_hz >= 0.0 && i.gyro_lowpass_hz < nyquist)) return bad("imu.gyro_lowpass_hz", "must be in [0, 1/(2*step_s))");
  if (!i.accel_bias_mps2.allFinite() || !i.gyro_bias_rad_s.allFinite()) return bad("imu biases", "must be finite");
  if (!(c.fall.max_tilt_rad > 0.0)) return bad("fall.max_tilt_rad", "must be > 0");
  if (!(c.fall.min_trunk_height_m >= 0.0)) return bad("fall.min_trunk_height_m", "must be >= 0");
  if (!(c.hang_lift_m >= 0.0 && c.hang_lift_m <= 1.0)) return bad("hang_lift_m", "must be in [0, 1] m");
  if (!(c.settle_s >= 0.0 && c.settle_s <= 10.0)) return bad("settle_s", "must be in [0, 10] s");
  if (!(c.fsr_inset_m >= 0.0 && c.fsr_inset_m < 0.03)) return bad("fsr_inset_m", "must be in [0, 0.03) m");
  if (!(c.fsr_loaded_threshold_n >= 0.0)) return bad("fsr_loaded_threshold_n", "must be >= 0");
  return {};
}

}  // namespace darwin::sim::ode
