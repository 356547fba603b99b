# darwin-walk configuration: every key, with its default. Units SI, angles in degrees where the key
# says _deg. Unknown keys are rejected. Load with: darwin-walk --config assets/controller/default.yaml
period: 0.01            # control period T (s); the paper runs at 100 Hz, darwin-sim's default
com_height: 0.20        # z_c of the cart-table model (m): the COM height in the walking crouch

preview:                # Katayama integral-type preview control, gains from the DARE
  horizon: 1.6          # preview time N*T (s)
  q: 1.0                # weight on the ZMP error
  r: 1.0e-6             # weight on the COM jerk increment

step:                   # footstep planner (paper 2.1) and swing foot (2.3)
  single_support: 0.25  # T_ss (s)
  double_support: 0.10  # T_ds (s)
  height: 0.03          # swing lift Z_g (m)
  swing_alpha: 0.25     # initial/terminal phase fraction of T_ss
  half_separation: 0.042  # d: lateral distance of each foot from the walk frame (m)
  initial_shift: 0.4    # S_0 period: ZMP from the midpoint to the first stance foot (s)
  final_shift: 0.4      # last double support, back to the midpoint (s)
  max_forward: 0.08     # per-step limits; commands that need more are refused
  max_backward: 0.05
  max_lateral: 0.04
  max_turn_deg: 20.05

zmp:
  delta: 0.0            # lateral compensation δ, inward > 0 (m)
  transition: linear    # ZMP transfer in double support: linear or smooth

body:
  com_offset: [-0.016, 0.0, -0.123]  # whole-body COM in the torso frame (m)
  torso_pitch_deg: 0.0
  reach_margin: 0.02    # start-up reach check margin (m)

gains:                  # MX-28 PID registers (Kp = P/8)
  leg_p: 32
  leg_i: 0
  leg_d: 0
  arm_p: 8
  head_p: 8

# Arms and head hold this pose (servo angles in degrees); the default is motion page 9 "walkready".
# upper_body_deg: {R_SHOULDER_PITCH: -48.3, L_SHOULDER_PITCH: 41.3}

imu:
  gyro_dps_per_count: 0.448   # UNCONFIRMED: 0.448 (CM730 fw), 0.896, or 3.125 (Webots/Bold)
  accel_z_sign: 1             # UNCONFIRMED on hardware: +1 reads ~640 upright

startup:
  move_time: 2.0        # glide from the present pose to the standing pose (s)
  settle_time: 0.5      # hold before walking (s)

safety:
  fall_tilt_deg: 40.0
  stop_timeout: 5.0     # finishing the step and standing may take this long (s)
  tilt_filter_time_constant: 0.5
  max_consecutive_bus_failures: 20
