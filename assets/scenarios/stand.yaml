# Quiet standing in the ROBOTIS "walkready" pose (motion page 9, dynamixel-cm730-mx28.md §5.3),
# servos powered and holding with the firmware default gains (P 32, I 0, D 0).
name: stand
end_time: 10.0
start_pose:
  #        1     2     3     4     5     6     7     8     9    10    11    12    13    14    15    16    17    18    19    20
  counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]
  servo_power: true
  torque_on: true
