#pragma once
// MX-28 actuator model: the servo's position loop acting on motor TORQUE (through PWM duty), a DC
// motor behind a 193:1 gear, and the torque it hands ODE every physics step.
//
// Firmware loop (MX-28 protocol-1 firmware as on the DARwIn-OP, e-manual control table):
//   Kp = P/8, Ki = I*1000/2048, Kd = D*4/1000 in firmware units, error e in encoder counts,
//   duty u = (Kp*e + Ki*sum(e*dt) + Kd*de/dt) / 512, clamped to +-max_duty * torque_limit.
// The /512 scale (duty = P * e_rad / 2pi for the P term) is derived twice: (1) the e-manual's
// compliance-slope equivalence "P 32 ~ slope 32, P 128 ~ slope 8" (P*slope = 1024, slope in
// 1024-per-300deg units = 4 counts) puts full duty at 4096/P counts, i.e. u = P*e_counts/4096;
// (2) Rhoban's oscilloscope identification of the same MX firmware family (MX-64/106) found
// duty = 0.158 * P * e_rad, and 1/(2pi) = 0.159. For P = 32 that is 5.1 duty per rad: 12.7 N*m/rad
// at standstill, full torque at 11.25 deg of error. The time units of the I and D terms (seconds
// assumed) are not documented by ROBOTIS (UNCONFIRMED); DARwIn-OP runs I = D = 0.
//
// Motor (DART dc_motor.py constants, darwin-op-model.md §9): kt = 0.0107 N*m/A, R = 8.3 ohm, N = 193:
//   tau = eta * N * kt * (V*u - N*kt*w) / R = tau_s(V) * u - b * w
//   tau_s(12 V) = 2.5 N*m (the data-sheet stall torque; eta = 0.8373 is chosen to give exactly that),
//   no-load speed V/(N*kt) = 5.81 rad/s = 55.5 rpm at 12 V (data sheet 55 rpm),
//   back-EMF damping b = eta*N^2*kt^2/R = 0.43 N*m*s/rad.
//
// How it is handed to ODE: as a TORQUE (dJointAddHingeTorque), computed once per physics step from
// the state at the start of the step, not as an ODE joint-motor constraint row. ODE's QuickStep
// converges badly with velocity-based motors (its documentation, dWorldQuickStep); a force-based
// servo adds no solver row, so the Gauss-Seidel sweep only has the hinges and contacts to resolve.
// Explicit is stable here because every servo-driven joint carries the rotor armature J
// (3.2e-3 kg*m^2, darwin-op-model §9) about its axis (ArmatureMode::ChildInertia):
//   damping   b*h/J = 0.43 * 1e-3 / 3.2e-3 = 0.13            (explicit Euler limit 2)
//   stiffness w*h = sqrt(k/J)*h, k = tau_s*P/(2pi) = 25.5 N*m/rad at P = 64: 0.09   (limit 2)
//   friction  slope f/w_s = 1.5 N*m*s/rad: 1.5 * 1e-3 / 3.2e-3 = 0.47
// Along a chain of parallel axes (hip pitch, knee, ankle pitch) the child-inertia armature of the
// three links gives the joint-space inertia at least ~0.2*J (smallest eigenvalue of the chain's
// ones-lower-triangular product), which still keeps b*h/I below 0.7. Without any armature
// (ArmatureMode::None) the foot about its roll axis has I ~ 1e-4 kg*m^2 and b*h/I = 4.3: unstable,
// so make_ode_plant refuses None together with the explicit drive.
// Coulomb friction f*clamp(w/w_s, -1, 1), w_s = 0.02 rad/s, is part of the same explicit torque,
// on or off (limp joints are armature-loaded too).
#include <cstdint>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

// Where the reflected rotor inertia goes (see the header comment and sim/ode/README.md).
enum class ArmatureMode {
  None,          // left out (only for rigid-body checks: the explicit servo drive is unstable without it)
  ChildInertia,  // J * a a^T added to the child body's inertia tensor (default; over-counts J when the
                 // whole link rotates in the world: sim/ode/README.md quantifies it)
};

struct Mx28Params {
  double gear_ratio = 193.0;            // N, MX-28 e-manual
  double motor_kt = 0.0107;             // N*m/A at the motor, DART dc_motor.py (Maxon RE-max 17 value)
  double motor_resistance = 8.3;        // ohm, same source
  double gear_efficiency = 0.8373;      // = 2.5 / (N*kt*12/R): data-sheet stall 2.5 N*m at 12 V
  double max_duty = 1.0;                // PWM ceiling (Rhoban measured 0.9625 on MX-64/106; 1.0 keeps the data-sheet stall)
  double armature = 3.2e-3;             // kg*m^2, reflected rotor inertia 0.868e-7 * 193^2 (§9, estimate)
  ArmatureMode armature_mode = ArmatureMode::ChildInertia;
  double coulomb_friction = 0.03;       // N*m at the output; Webots DARwIn-OP 0.025, MX-64/106 sys-id 0.1 scaled by stall ratio ~0.04
  double friction_smoothing_rad_s = 0.02;  // w_s of the smoothed Coulomb law while the servo drives
  double viscous_friction = 0.0;        // N*m*s/rad on top of back-EMF (gear losses); none identified
  double backlash_rad = 0.0;            // total play; data sheet 20 arcmin = 0.0058 rad (off by default)
  int encoder_counts = 4096;            // AS5045, 12 bit
  bool quantize_feedback = true;        // the firmware sees whole encoder counts
  bool back_emf_when_limp = false;      // torque off = H-bridge coast (no braking current); true = short brake
  double integral_limit_duty = 1.0;     // anti-windup: |Ki*integral| <= this duty

  double stall_torque(double volts) const { return gear_efficiency * gear_ratio * motor_kt * volts / motor_resistance; }
  double no_load_speed(double volts) const { return volts / (gear_ratio * motor_kt); }
  double back_emf_damping() const {
    return gear_efficiency * gear_ratio * gear_ratio * motor_kt * motor_kt / motor_resistance;
  }
  // Register -> duty gains (see the header comment), per rad, per rad*s, per rad/s.
  static double kp_duty_per_rad(std::uint8_t p) { return p / 8.0 / 512.0 * 4096.0 / (2.0 * 3.14159265358979323846); }
  static double ki_duty_per_rad_s(std::uint8_t i) { return i * 1000.0 / 2048.0 / 512.0 * 4096.0 / (2.0 * 3.14159265358979323846); }
  static double kd_duty_per_rad_per_s(std::uint8_t d) { return d * 4.0 / 1000.0 / 512.0 * 4096.0 / (2.0 * 3.14159265358979323846); }
};

// One servo's firmware + motor state. Pure arithmetic, no ODE, so it can be tested alone.
class Mx28Servo {
 public:
  explicit Mx28Servo(const Mx28Params& params = {}) : p_(params) {}

  void set_params(const Mx28Params& p) { p_ = p; }
  const Mx28Params& params() const { return p_; }

  // Starts holding `angle` (set-point, backlash gear and integrator reset).
  void reset(double servo_angle_rad);

  // The output torque (N*m, servo sign convention) to apply over the next physics step of length h,
  // from the present output angle and rate: firmware loop, motor, back-EMF, friction, backlash.
  double drive(const ServoCommand& cmd, bool powered, double volts, double angle, double rate, double h);

  double duty() const { return duty_; }
  double motor_torque() const { return motor_torque_; }  // tau_s*u - b*w (electrical), N*m: Present Load
  double output_torque() const { return output_torque_; }  // what drive() applied: electrical - losses
  double setpoint() const { return setpoint_; }
  double quantize(double angle) const;
  bool engaged() const { return engaged_; }
  double friction_torque(double rate) const;

 private:
  Mx28Params p_;
  double setpoint_ = 0.0;
  double integral_ = 0.0;
  double gear_ = 0.0;       // motor-side angle (backlash model)
  double duty_ = 0.0;
  double motor_torque_ = 0.0;
  double output_torque_ = 0.0;
  bool engaged_ = true;
  bool was_enabled_ = false;
};

}  // namespace darwin::sim::ode
