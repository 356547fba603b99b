# The CM730's buttons as a user presses them on the robot (darwin-walk --buttons; buttons 0.2 s each,
# bit 0 = MODE, bit 1 = START as the ROBOTIS framework reads them). darwin-walk needs 2.5 s to glide
# to the standing pose and settle; then, standing ("ready", head LED green):
#   3.0 s MODE   balance mode gyro -> fuzzy (eye LED green -> magenta)
#   3.6 s START  walk the --walk schedule (head LED blue)
#   7.6 s START  finish the step and stand (cyan), then ready again (green)
#   9.6 s MODE   fuzzy -> lqr (eye LED yellow)
#  10.2 s START  walk again, in lqr; a SIGTERM then finishes the step, stands and exits.
name: buttons
end_time: 30.0
start_pose:
  counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]
  servo_power: true
  torque_on: true
buttons:
  - {time: 3.0, duration: 0.2, button: mode}
  - {time: 3.6, duration: 0.2, button: start}
  - {time: 7.6, duration: 0.2, button: start}
  - {time: 9.6, duration: 0.2, button: mode}
  - {time: 10.2, duration: 0.2, button: start}
