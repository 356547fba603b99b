# The paper's disturbance (Figs. 11-12): a coronal (sideways) push on the trunk at t = 1.5 s.
# The paper gives no magnitude. 8 N for 0.1 s (0.8 N*s, about 0.27 m/s of the whole robot) at the
# trunk's COM height, from the robot's right towards its left (+y): a standing robot in walkready
# survives it, and it is clearly visible in the accelerometer (about 2.7 m/s^2 on y).
name: push-sideways
end_time: 5.0
start_pose:
  counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]
  servo_power: true
  torque_on: true
pushes:
  - {time: 1.5, duration: 0.1, force: [0.0, 8.0, 0.0], point: [-0.05, 0.0, -0.08]}
