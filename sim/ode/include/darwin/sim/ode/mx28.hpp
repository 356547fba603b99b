#pragma once
// MX-28 actuator model: the servo's position loop acting on motor TORQUE (through PWM duty), a DC
// motor behind a 193:1 gear, and how that is handed to ODE without the instability of explicit damping.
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
// Stability (simulation-notes.md): an explicit damper of 0.43 N*m*s/rad on a 1e-4 kg*m^2 foot at 1 ms
// steps is unstable (b*h/I = 4.3 > 2). The model therefore never applies damping explicitly: the
// whole motor torque, including the reflected rotor inertia J (armature, 3.2e-3 kg*m^2, §9) is written
// as ONE soft velocity constraint on the hinge (ODE joint motor: dParamVel, dParamFMax, dParamCFM):
//   tau = c*(v* - w_next) + (J/h)*(w_now - w_next) = C*(v' - w_next),   C = c + J/h,
//   v' = (c*v* + (J/h)*w_now)/C,  CFM = 1/C  (ODE enforces J_row*v = vel - CFM*lambda implicitly).
// In the unsaturated region c = b + tau_s*Kd' and c*v* = tau_s*(Kp'*e + Ki'*I); when the duty
// saturates c = b and c*v* = tau_s*u_max. The P/I part is explicit (its stiffness is far inside the
// explicit limit: k*h^2/I = 0.13 for P = 32 on the foot), damping and armature are implicit, so the
// servo is unconditionally stable with respect to b and J. The armature acts between parent and child
// (like the real rotor, whose spin is relative), not added to the child's rigid-body inertia, so a
// falling robot does not carry 20 rotors' worth of fake inertia.
// Coulomb friction f: while the motor row is soft (servo on) it is added to the row explicitly as
// f*clamp(w/w_s, -1, 1), w_s = 0.02 rad/s; its slope f/w_s = 1.5 N*m*s/rad is explicit-stable because
// every servo-driven link carries at least the armature (h*1.5/3.2e-3 = 0.5 < 2). While the servo is
// limp (coast) or the backlash gap is open, the row IS the friction: an exact bounded constraint
// (vel 0, FMax = f). Joint stops use a separate one-axis angular motor that is only enabled near a
// limit, so the hinge motor is never "powered at a stop" (ODE then applies FMax explicitly).
#include <cstdint>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

// Where the reflected rotor inertia goes (see the header comment and sim/ode/README.md).
enum class ArmatureMode {
  None,          // left out
  ChildInertia,  // J * a a^T added to the child body's inertia tensor (default: cheap, converges at 20
                 // QuickStep iterations; over-counts J when the whole link rotates in the world)
  JointRow,      // exact joint-space armature inside the implicit motor row; QuickStep needs ~100+
                 // iterations to converge with it (at 20 the robot sags and buzzes)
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

// What one servo asks of the physics engine for the next step.
struct MotorRow {
  bool active = false;       // false: no motor constraint (limp with no armature, or backlash gap open)
  double target_velocity = 0.0;  // dParamVel
  double cfm = 0.0;              // dParamCFM = 1/C
  double fmax = 0.0;             // dParamFMax (a loose cap; the torque law itself lives in vel/cfm)
};

// One servo's firmware + motor state. Pure arithmetic, no ODE, so it can be tested alone.
class Mx28Servo {
 public:
  explicit Mx28Servo(const Mx28Params& params = {}) : p_(params) {}

  void set_params(const Mx28Params& p) { p_ = p; }
  const Mx28Params& params() const { return p_; }

  // Starts holding `angle` (set-point, backlash gear and integrator reset).
  void reset(double servo_angle_rad);

  // Computes the motor row for the next step from the present output angle and rate.
  MotorRow plan(const ServoCommand& cmd, bool powered, double volts, double angle, double rate, double h);
  // After the step: the new rate gives the electrical torque (for Present Load) and moves the backlash gear.
  void finish(double volts, double angle, double new_rate);

  double duty() const { return duty_; }
  double motor_torque() const { return motor_torque_; }  // tau_s*u - b*w (electrical, before armature), N*m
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
  bool energised_ = false;
  bool engaged_ = true;
  bool was_enabled_ = false;
};

}  // namespace darwin::sim::ode
