# The robot in a person's hands for `dxl imu-calibrate --scripted` (hil/README.md): lifted clear of the
# floor, held upright and still, turned 360 deg counter-clockwise about the vertical axis and back,
# then held still upside down, on its back, on its front, on its left side and on its right side, the
# steps of the tool in its order. Every motion starts and stops smoothly (sim/ode/README.md, "held");
# every pose is held still for 2 s, more than the 1.3 s the tool needs (a 1 s window after 0.3 s of
# settling).
#
# The turns: a full turn each way over 5 s, with a raised-cosine rate (ramp = move / 2), which peaks
# at 2 x 360 / 5 = 144 deg/s: 321 counts from the zero at the default 0.448 dps/count (the CM730
# saturates at 511 counts, about 229 deg/s), 46 counts at 3.125. Why not 90 deg: at 3.125 dps/count
# a 90 deg turn is only 29 counts*s of GYRO_Z, which the tool refuses (under 50 counts*s, where a
# zero known to half a count over the 5 s turn would be 5 % of it). Why not a constant rate (the
# default ramp): a constant rate reads as one constant count, whose rounding is then not averaged
# out: 25.6 counts at 3.125 read as 26, and the scale came out 1.1 % low. Measured errors: hil/README.md.
#
#   darwin-sim --pty /tmp/sim --plant ode --clock lockstep --scenario assets/scenarios/imu-calibration.yaml &
#   dxl --port /tmp/sim imu-calibrate --scripted --clock lockstep --out imu.yaml
name: imu-calibration
end_time: 40.0
start_pose:
  # walkready (stand.yaml): the limbs hang in it while the trunk is held
  counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]
  servo_power: true
  torque_on: true
held:
  # trunk origin 0.55 m up: every limb clears the floor in every pose (standing it is at 0.315 m)
  - {time: 0.0, duration: 3.5, move: 1.5, pose: upright, height: 0.55}         # step 1: upright
  - {time: 3.5, duration: 7.0, move: 5.0, ramp: 2.5, turn: {axis: z, angle_deg: 360}}     # step 2: counter-clockwise
  - {time: 10.5, duration: 7.0, move: 5.0, ramp: 2.5, turn: {axis: z, angle_deg: -360}}   # step 3: clockwise, back
  - {time: 17.5, duration: 3.5, move: 1.5, pose: upside_down}                  # step 4
  - {time: 21.0, duration: 3.5, move: 1.5, pose: on_back}                      # step 5
  - {time: 24.5, duration: 3.5, move: 1.5, pose: on_front}                     # step 6
  - {time: 28.0, duration: 3.5, move: 1.5, pose: on_left_side}                 # step 7
  - {time: 31.5, duration: 3.5, move: 1.5, pose: on_right_side}                # step 8
  - {time: 35.0, duration: 5.0, move: 1.5, pose: upright}                      # back upright until the end
