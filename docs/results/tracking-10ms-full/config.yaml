zmp:
  correction: multibody
  multibody_horizon: 0.4
step:
  landing_speed: 0.03
balance:
  joint_feedback_everywhere: true
