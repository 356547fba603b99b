# Servo ID <-> URDF joint map for assets/darwin-op.urdf (ID order: darwin-op-model.md §2,
# dynamixel-cm730-mx28.md §5.1).
#
# sign: +1 means "servo value rising = positive right-hand rotation of the child link about the joint
# axis written in the URDF". The URDF axes are the world axes of darwin-op-model.md §5.2, which already
# carry the servo direction (§7: Webots uses no per-joint sign, the direction is built into the axis;
# checked against the ROBOTIS walking-engine signs and DART's hardware squat pose), so every sign is +1.
# offset_rad: servo angle at which the URDF joint angle is zero (0 for every joint: servo 2048 = the
# zero pose of the model).
# joint angle = sign * (servo angle - offset_rad),  servo angle = (value - 2048) * 2*pi/4096.
servos:
  - {id: 1,  name: R_SHOULDER_PITCH, joint: ShoulderR, sign: 1, offset_rad: 0.0}
  - {id: 2,  name: L_SHOULDER_PITCH, joint: ShoulderL, sign: 1, offset_rad: 0.0}
  - {id: 3,  name: R_SHOULDER_ROLL,  joint: ArmUpperR, sign: 1, offset_rad: 0.0}
  - {id: 4,  name: L_SHOULDER_ROLL,  joint: ArmUpperL, sign: 1, offset_rad: 0.0}
  - {id: 5,  name: R_ELBOW,          joint: ArmLowerR, sign: 1, offset_rad: 0.0}
  - {id: 6,  name: L_ELBOW,          joint: ArmLowerL, sign: 1, offset_rad: 0.0}
  - {id: 7,  name: R_HIP_YAW,        joint: PelvYR,    sign: 1, offset_rad: 0.0}
  - {id: 8,  name: L_HIP_YAW,        joint: PelvYL,    sign: 1, offset_rad: 0.0}
  - {id: 9,  name: R_HIP_ROLL,       joint: PelvR,     sign: 1, offset_rad: 0.0}
  - {id: 10, name: L_HIP_ROLL,       joint: PelvL,     sign: 1, offset_rad: 0.0}
  - {id: 11, name: R_HIP_PITCH,      joint: LegUpperR, sign: 1, offset_rad: 0.0}
  - {id: 12, name: L_HIP_PITCH,      joint: LegUpperL, sign: 1, offset_rad: 0.0}
  - {id: 13, name: R_KNEE,           joint: LegLowerR, sign: 1, offset_rad: 0.0}
  - {id: 14, name: L_KNEE,           joint: LegLowerL, sign: 1, offset_rad: 0.0}
  - {id: 15, name: R_ANKLE_PITCH,    joint: AnkleR,    sign: 1, offset_rad: 0.0}
  - {id: 16, name: L_ANKLE_PITCH,    joint: AnkleL,    sign: 1, offset_rad: 0.0}
  - {id: 17, name: R_ANKLE_ROLL,     joint: FootR,     sign: 1, offset_rad: 0.0}
  - {id: 18, name: L_ANKLE_ROLL,     joint: FootL,     sign: 1, offset_rad: 0.0}
  - {id: 19, name: HEAD_PAN,         joint: Neck,      sign: 1, offset_rad: 0.0}
  - {id: 20, name: HEAD_TILT,        joint: Head,      sign: 1, offset_rad: 0.0}

# Links and collision shapes the plant needs by name.
trunk_link: body            # carries the IMU and receives scenario pushes
feet:
  right: {link: footR, sole_collision: sole}
  left:  {link: footL, sole_collision: sole}
imu:
  accelerometer_link: accelerometer   # massless frames fixed to the trunk in the URDF (§8)
  gyro_link: gyro
