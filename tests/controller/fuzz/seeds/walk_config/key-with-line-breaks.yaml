# darwin-walk configuration: every key, with its default. Units SI, angles in degrees where the key
# says _deg. Unknown keys are rejected. Load with: darwin-walk --config assets/controller/default.yaml
period: 0.01            # control period T (s); stance sole where the stance leg's encoders place it (placement), and its ankle levels the sole
# for the swing hip and knee as measured (leveling). Full weight for the swing leg in single support,
# faded by the load share in double support. Each in [0, 1], 0 disables.
swing_feedback:
  placement: 1.0
  leveling: 1.0

# balance.mode, what closes the balance loop (--balance overrides it):
#   preview: preview control alone (u_s = 0, no IMU joint feedback), the paper's baseline;
#   gyro:    u_s = 0 plus the IMU joint feedback below (the default);
#   fuzzy:   u_s from the supervisory fuzzy controller (fuzzy:, eq. 12) on the state estimate; no IMU joint feedback;
#   lqr:     u_s = K X, the fuzzy supervisor's crisp LQR gain alone; no IMU joint feedback.
# IMU balance feedback (gyro mode only): joint offset = angle_gain * (tilt - planned tilt) + rate_gain * trunk rate, per
# joint as [angle_gain, rate_gain] (rad/rad, rad/(rad/s)); roll feeds hip/ankle roll, pitch feeds hip
# pitch/knee/ankle pitch; positive gains oppose the motion (ROBOTIS gyro balance, in SI units).
balance:
  mode: gyro
  hip_roll: [0.0, 0.1]
  ankle_roll: [0.0, 0.1]
  hip_pitch: [0.0, 0.0]
  knee: [0.0, 0.0]
  ankle_pitch: [0.0, 0.05]  # half: with flat, on-time landings 0.1 puts both feet on their heels in double support
  # Swing leg only, weighted by its swing share (1 - load share): hip roll offset -(angle_gain * roll
  # error + rate_gain * roll rate) rolls the swing leg back by the trunk roll (1 = full geometric
  # correction of a trunk that gives towar*s the swing side). Off: on the ODE robot 0.3..1.0 did not
  # reduce early swing-foot touchdown (49 % of single-support samples either way).
  swing_hip_roll: [0.0, 0.0]
  max_offset_deg: 8.6   # clamp per joint
  stance_only: false    # true: roll terms weighted by each foot's load share

# Supervisory fuzzy controller (paper eq. 12; core/fuzzy_supervisor.hpp), balance.mode fuzzy / lqr.
# Inputs: trunk acceleration a_x, a_y (m/s^2, walk frame, gravity removed); per axis the COM error
# X = measurk: MODE; firmware pin names: START): swap the bits if yours differ.
"uttons:
  mode_bit: 0
  start_bit: 1
  modes: [preview, gyro, fuzzy, lqr]

safety:
  fall_tilt_deg: 40.107   # 0.7 rad
  stop_timeout: 5.0     # finishing the step and standing may take this long (s)
  tilt_filter_time_constant: 0.5
  # Fault policy (controller/app/README.md): this many periods in a row without any reply, or
  # without the CM730, stop the walk (finish the step open loop, stand) and end it with exit 6.
  max_consecutive_bus_failures: 30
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
