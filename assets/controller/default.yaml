# darwin-walk configuration: every key, with its default. Units SI, angles in degrees where the key
# says _deg. Unknown keys are rejected. Load with: darwin-walk --config assets/controller/default.yaml
period: 0.01            # control period T (s); the paper runs at 100 Hz, darwin-sim's default
com_height: 0.20        # z_c of the cart-table model (m): the COM height in the walking crouch

preview:                # Katayama integral-type preview control, gains from the DARE
  horizon: 1.6          # preview time N*T (s)
  q: 1.0                # weight on the ZMP error
  r: 1.0e-6             # weight on the COM jerk increment

step:                   # footstep planner (paper 2.1) and swing foot (2.3)
  single_support: 0.4   # T_ss (s); 0.25 s needs ~12 rad/s at the swing knee (MX-28: 5.8 no-load)
  double_support: 0.10  # T_ds (s)
  height: 0.02          # swing lift Z_g (m)
  swing_alpha: 0.5      # initial/terminal phase fraction of T_ss (0.5: up, then straight down)
  landing_speed: 0.125  # downward swing-foot speed at touch-down (m/s), <= 2.5 Z_g / (alpha T_ss): a foot
                        # that descends to rest lands early by tens of ms for each mm it is low or tilted
  half_separation: 0.042  # d: lateral distance of each foot from the walk frame (m)
  initial_shift: 0.4    # S_0 period: ZMP from the midpoint to the first stance foot (s)
  final_shift: 0.4      # last double support, back to the midpoint (s)
  max_forward: 0.08     # per-step limits; commands that need more are refused
  max_backward: 0.05
  max_lateral: 0.06
  max_turn_deg: 20.05

zmp:
  delta: 0.0            # lateral compensation δ, inward > 0 (m)
  transition: linear    # ZMP transfer in double support: linear or smooth
  correction: multibody # none, or multibody: Kajita's second preview stage. The COM is moved until the multibody ZMP
                        # of the planned motion (link masses, legs by IK, arms and head as held) is on the
                        # reference, over multibody_horizon ahead; needs body.com_model lumped
  multibody_horizon: 0.4  # s, <= preview.horizon (0.8 tracks worse on the robot: docs/results.md)

body:
  com_offset: [-0.016, 0.0, -0.123]  # whole-body COM in the torso frame (m)
  com_model: lumped     # lumped: the COM is com_offset in the torso frame; links: the torso is moved until
                        # the link-by-link mass model's COM (legs as solved, arms and head as held) is on the plan
  torso_pitch_deg: 0.0
  reach_margin: 0.02    # start-up reach check margin (m)

gains:                  # MX-28 PID registers (Kp = P/8)
  leg_p: 64             # or per joint: [hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll]
  leg_i: 0
  leg_d: 0
  arm_p: 8
  head_p: 8

# Servo compliance compensation: each leg goal gets tau/K added, tau the static joint torque of the
# planned pose (cart-table ground force m(a+g) through the model ZMP, split between the feet by the ZMP,
# plus the legs' own weight), K = P * stall_torque / (2 pi) the MX-28 P-loop stiffness (25.5 N m/rad
# at P = 64). Cancels the knee / hip-roll sag (ROBOTIS's hip_pitch_offset / pelvis_offset, from a model).
# Leave gain 0 with leg_i > 0 (the integral removes the sag itself).
compliance:
  gain: 1.0             # 0 disables, 1 = full model
  stall_torque: 2.5     # N m at the supply voltage (MX-28 data sheet, 12 V)
  total_mass: 2.925     # kg
  leg_mass: [0.194, 0.119, 0.070, 0.246]  # kg per leg: hip links, thigh, shank, ankle + foot
  max_offset_deg: 11.459  # clamp per joint (0.2 rad)
  # Velocity lead: a P-loop servo follows a moving goal tau = 2 pi / (P * no_load_speed) late even
  # unloaded (17 ms at P = 64), so each leg goal leads its plan by velocity_gain * tau * (planned joint
  # rate). Same max_offset_deg clamp.
  velocity_gain: 1.0    # 0 disables, 1 = the MX-28 model
  no_load_speed: 5.76   # rad/s (MX-28 data sheet: 55 rpm at 12 V)

# The swing foot from the measured legs (encoders only; core/swing_feedback.hpp): its target is put on
# the stance sole where the stance leg's encoders place it (placement), and its ankle levels the sole
# for the swing hip and knee as measured (leveling). Full weight for the swing leg in single support,
# faded by the load share in double support. Each in [0, 1], 0 disables.
swing_feedback:
  placement: 1.0
  leveling: 1.0
  # During recovery steps only (gyro+step, fuzzy+step): the placement also turns the swing pose back
  # by the trunk's measured tilt about the stance sole's edge, so a tipped robot's foot reaches the
  # ground where the plan puts it. Off: it did land the foot there, but the robot then fell at lower
  # impulses (gyro+step, paper's push +y: 0.82 against 2.31 N*s; standing +x 1.54 against 1.66;
  # docs/results.md).
  tilt: 0.0

# balance.mode, what closes the balance loop (--balance overrides it):
#   preview: preview control alone (u_s = 0, no IMU joint feedback), the paper's baseline;
#   gyro:    u_s = 0 plus the IMU joint feedback below;
#   fuzzy:   u_s from the supervisory fuzzy controller (fuzzy:, eq. 12) on the state estimate, plus the
#            IMU joint feedback while joint_feedback_everywhere;
#   lqr:     u_s = K X, the fuzzy supervisor's crisp LQR gain alone, plus that joint feedback likewise
#            (the default: of the four it tracks best, 18.2 mm, and its pushes are level with fuzzy's
#            or better; docs/results.md).
#   gyro+step, fuzzy+step: gyro or fuzzy plus recovery steps (step_adjust: below).
# IMU balance feedback (gyro modes, and fuzzy / lqr while joint_feedback_everywhere): joint offset = angle_gain * (tilt - planned tilt) + rate_gain * trunk rate, per
# joint as [angle_gain, rate_gain] (rad/rad, rad/(rad/s)); roll feeds hip/ankle roll, pitch feeds hip
# pitch/knee/ankle pitch; positive gains oppose the motion (ROBOTIS gyro balance, in SI units).
balance:
  mode: lqr
  hip_roll: [0.0, 0.1]
  ankle_roll: [0.0, 0.1]
  hip_pitch: [0.0, 0.0]
  knee: [0.0, 0.0]
  ankle_pitch: [0.0, 0.05]  # half: with flat, on-time landings 0.1 puts both feet on their heels in double support
  # Swing leg only, weighted by its swing share (1 - load share): hip roll offset -(angle_gain * roll
  # error + rate_gain * roll rate) rolls the swing leg back by the trunk roll (1 = full geometric
  # correction of a trunk that gives towards the swing side). Off: on the ODE robot 0.3..1.0 did not
  # reduce early swing-foot touchdown (49 % of single-support samples either way).
  swing_hip_roll: [0.0, 0.0]
  max_offset_deg: 8.6   # clamp per joint
  stance_only: false    # true: roll terms weighted by each foot's load share
  # The joint feedback above in the fuzzy and lqr modes too (the supervisor on top of the
  # stabiliser); preview never has it, the gyro modes always. false: u_s alone, as the paper has it.
  joint_feedback_everywhere: true

# Supervisory fuzzy controller (paper eq. 12; core/fuzzy_supervisor.hpp), balance.mode fuzzy / lqr.
# Inputs: trunk acceleration a_x, a_y (m/s^2, walk frame, gravity removed); per axis the COM error
# X = measured - planned [position, velocity, acceleration]. Three Gaussians per axis,
# mu = exp(-((a - centre) / sigma)^2); rule (a_x term, a_y term) gets gain rule_scale * K, K the LQR
# gain of the cart-table error dynamics (period T, jerk input) for q, r; u_s = sum w_j G_j X (m/s^3).
# The default gait accelerates the COM up to 1.36 m/s^2 (lateral) / 1.25 (forward); the sole edge
# holds ~2.5 m/s^2. Outer centres at +-3 put the zero/outer crossover at +-1.5 m/s^2, above walking.
# Inputs beyond the outer centres are held at them.
fuzzy:
  x:
    centre: [-3.0, 0.0, 3.0]    # negative, zero, positive (m/s^2), strictly increasing
    sigma: [1.5, 1.5, 1.5]      # > 0 (m/s^2)
  y:
    centre: [-3.0, 0.0, 3.0]
    sigma: [1.5, 1.5, 1.5]
  rule_scale:                   # rows a_x negative/zero/positive, columns a_y negative/zero/positive
    - [1.5, 1.0, 1.5]           # each >= 0; a scale > 0 must keep scale * K stabilising (~0.27..10.5)
    - [1.0, 1.0, 1.0]           # K in normal walking (0.5 there tracks 22.2 against 19.6 mm)
    - [1.5, 1.0, 1.5]           # 1.5 K when both axes are outer
  q: [1.0, 0.0, 0.0]            # LQR weights on the error [position, velocity, acceleration]; q[0] > 0
  r: 1.0e-6                     # weight on the correction jerk; gives K = [904.8, 185.6, 19.04]

# Arms and head hold this pose (servo angles in degrees); the default is motion page 9 "walkready".
# upper_body_deg: {R_SHOULDER_PITCH: -48.3, L_SHOULDER_PITCH: 41.3}

imu:
  gyro_dps_per_count: 0.448   # UNCONFIRMED: 0.448 (CM730 fw), 0.896, or 3.125 (Webots/Bold)
  accel_z_sign: 1             # UNCONFIRMED on hardware: +1 reads ~640 upright
  # Per unit: `dxl imu-calibrate` measures these (and the two keys above) and writes them; CM730
  # channel order X, Y, Z. The defaults are the firmware's nominal encoding (docs/dynamixel-cm730-mx28.md §3.2).
  gyro_zero_counts: [512, 512, 512]     # at rest
  accel_zero_counts: [512, 512, 512]    # at 0 g
  accel_counts_per_g: [128, 128, 128]   # LIS331DLH at +-4 g

startup:
  move_time: 2.0        # glide from the present pose to the standing pose (s)
  settle_time: 0.5      # hold before walking (s)
  # Checked at connect, before anything moves; a failure names every problem, turns the head LED red
  # and exits 4. Defaults: the DARwIn-OP's parts (docs/dynamixel-cm730-mx28.md).
  checks: true
  min_voltage_v: 10.0   # CM730 VOLTAGE; the MX-28's operating range starts at 10 V (ROBOTIS e-manual)
  cm730_model: 29440    # 0x7300
  servo_model: 29       # MX-28
  min_servo_firmware: 27  # 0x1B: the ROBOTIS framework refuses 4096-step motion on older MX-28 firmware

# Recovery steps (balance modes gyro+step and fuzzy+step; controller/core/step_adjuster.hpp): when the
# capture-point error (state estimate minus plan, high-passed) exceeds `trigger`, the next landing
# moves by gain x that error, slewed at max_rate, within these limits of the planned landing (in the
# swing foot's heading frame; the limits are reachable by the leg IK, tested). Undisturbed walking
# stays below the trigger (p99 23 mm, max 45 mm at the start): the plan is then unchanged.
step_adjust:
  trigger: 0.04               # m
  gain: 1.0
  high_pass_time: 2.0         # s: slower drifts (the estimate's calibration offset) are no push
  max_forward: 0.0            # m; 0: after a sideways push the fore-aft error swings with the trunk's
  max_backward: 0.0           #   pitch, and landings that followed it did worse (measured)
  max_outward: 0.03
  max_inward: 0.005           # towards the stance foot: the feet must not collide
  max_rate: 0.6               # m/s
  min_time_to_touchdown: 0.06 # s
  # Standing: past the trigger, step with the foot on the capture point's side after a short shift
  # (a walk's 0.4 s is too slow), then close the feet. That step may move fore-aft too.
  step_out: true
  step_out_shift: 0.1         # s
  standing_max_forward: 0.05  # m
  standing_max_backward: 0.04 # m
  # Sideways the push-side foot carries the robot (rolled onto its edge) and cannot lift: a step out
  # lowered the threshold (measured), so only mostly fore-aft pushes step out unless this is true.
  step_out_sideways: false
  step_out_rearm: 1.0         # s without a step out after a recovery (the trunk's rebound is no push)
  recovery_hold: 0.6          # s a recovery lasts after the error was last past the trigger
  supervisor_share: 1.0       # fuzzy+step: the share of u_s kept while recovering
  # Walking: when the push asks the foot in flight for more than the limits above allow (outward,
  # towards the stance side, or fore-aft, held at 0 above), land it up to max_hasten sooner
  # (hasten_rate s per s, single support never below min_single_support): the other foot steps next.
  max_hasten: 0.0             # s; 0: off
  hasten_rate: 0.5            # s/s
  hasten_trigger: 0.01        # m beyond the limits
  min_single_support: 0.25    # s

# The CM730's buttons (darwin-walk --buttons): START walks the --walk schedule and, pressed again,
# finishes the step and stands; MODE (while standing) steps through `modes`. Which physical button
# sets bit 0 is UNCONFIRMED (framework: MODE; firmware pin names: START): swap the bits if yours differ.
buttons:
  mode_bit: 0
  start_bit: 1
  modes: [preview, gyro, fuzzy, lqr, gyro+step, fuzzy+step]

safety:
  fall_tilt_deg: 40.107   # 0.7 rad
  stop_timeout: 5.0     # finishing the step and standing may take this long (s)
  tilt_filter_time_constant: 0.5
  # Fault policy (controller/app/README.md): this many periods in a row without any reply, or
  # without the CM730, stop the walk (finish the step open loop, stand) and end it with exit 6.
  max_consecutive_bus_failures: 10
  alarm_torque_limit: 0.5   # an overloaded / overheated servo (firmware cut its torque) gets this back
  alarm_gain_scale: 0.5     # and its P gain times this, while the robot finishes the step and stands
  max_goal_rate: 20.0       # rad/s: no goal moves faster (walking needs up to ~9 rad/s at the hip roll)

# FSR feet (IDs 111/112, optional): when both boards answer, zmp_meas is their centre of pressure.
# Cell positions of FSR1..FSR4 in each sole frame (origin under the ankle axis, x forward, y left).
# UNCONFIRMED on hardware (the e-manual's figure is an image); the default is the sole box corners in
# the order front-left, front-right, rear-right, rear-left of each sole (as darwin-sim reports them).
fsr:
  cells_left_m: [[0.0515, 0.044], [0.0515, -0.022], [-0.0535, -0.022], [-0.0535, 0.044]]
  cells_right_m: [[0.0515, 0.022], [0.0515, -0.044], [-0.0535, -0.044], [-0.0535, 0.022]]
  min_total_newton: 2.0
