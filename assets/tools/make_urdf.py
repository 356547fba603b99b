#!/usr/bin/env python3
"""Writes assets/darwin-op.urdf from the tables of docs/darwin-op-model.md.

Every number below is copied from that fact sheet (its source is the Webots 8 DARwIn-OP model,
"WB-V8"); the script only rearranges them into URDF. Run it from anywhere:
    python3 assets/tools/make_urdf.py > assets/darwin-op.urdf

Frame convention of the generated file (darwin-op-model.md §1, §5):
  * x forward, y left, z up; every link frame is parallel to the world frame at the zero pose
    (all joints 0 = every servo at 2048) and sits on its parent joint's anchor (§5.2);
  * the torso ("body") frame origin is the torso origin of §1 (on the shoulder-pitch line), which is
    0.3417 m above the soles at the zero pose;
  * inertial tensors are about the link COM on world-parallel axes (§5.1), so inertial rpy = 0;
  * joint axes are the world axes of §5.2, whose sign is the servo sign (§7): a positive right-hand
    rotation of the child about the axis = a rising servo value.
"""
import math
import sys

Z0 = 0.3417  # torso origin above the soles at the zero pose (§5)

# link: (parent joint name or None, mass kg [§4 full precision], COM world (§5.1), inertia world (§5.1))
# inertia = (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the COM, world axes at the zero pose.
LINKS = {
    # Torso COM: WB-V8 value (0, -0.08, -0.05) old frame = (-0.05, 0, -0.08) from the torso origin
    # (the "webots" variant of assets/darwin-op-variants.yaml; §5.3).  Torso tensor: the six WB-V8
    # numbers read in the ROS frame (x fwd, y lat, z up), the reading in which the lateral products
    # are small as a left/right-symmetric torso needs (§5.3); same principal moments as §5.1's row.
    "body":      (0.975599, (-0.0500, 0.0000, 0.2617), (3.1081800e-3, 6.3787776e-3, 5.3316425e-3, -2.5460189e-4, 2.0318174e-3, 1.6417863e-4)),
    "neck":      (0.0243577, (-0.0007, 0.0014, 0.3761), (1.138e-05, 5.141e-06, 8.192e-06, -2.473e-08, -1.922e-07, -5.753e-07)),
    "head":      (0.158042, (0.0185, 0.0001, 0.4004), (1.290e-04, 1.240e-04, 1.046e-04, 5.010e-07, 1.001e-06, 6.091e-07)),
    # shoulderL's WB-V8 COM y (0.012641) looks like a digit typo of the right side's 0.010241 (§5.3);
    # both sides use the right-side value, i.e. world z 0.3519.
    "shoulderR": (0.025913, (0.0014, -0.0685, 0.3519), (5.477e-06, 9.776e-06, 1.051e-05, 4.517e-07, 3.341e-07, -1.691e-06)),
    "armUpperR": (0.168377, (0.0007, -0.1081, 0.3005), (1.134e-04, 8.214e-05, 7.798e-05, 1.914e-06, 6.673e-07, -4.197e-05)),
    "armLowerR": (0.0592885, (0.0618, -0.1387, 0.2784), (2.119e-05, 8.641e-05, 8.729e-05, 8.335e-06, 8.369e-07, -4.909e-09)),
    "shoulderL": (0.025913, (0.0014, 0.0685, 0.3519), (5.477e-06, 9.776e-06, 1.051e-05, -4.517e-07, 3.341e-07, 1.691e-06)),
    "armUpperL": (0.168377, (0.0007, 0.1081, 0.3005), (1.134e-04, 8.214e-05, 7.798e-05, -1.914e-06, 6.673e-07, 4.197e-05)),
    "armLowerL": (0.0592885, (0.0618, 0.1387, 0.2784), (2.119e-05, 8.641e-05, 8.729e-05, -8.335e-06, 8.369e-07, 4.909e-09)),
    "pelvYR":    (0.0270692, (-0.0045, -0.0370, 0.2379), (6.183e-06, 1.502e-05, 1.133e-05, 0.0, -7.335e-07, 0.0)),
    "pelvR":     (0.167108, (-0.0232, -0.0371, 0.2056), (4.188e-05, 1.226e-04, 1.107e-04, -8.114e-07, -7.164e-06, -7.113e-07)),
    "legUpperR": (0.119043, (-0.0043, -0.0367, 0.1565), (1.149e-04, 9.795e-05, 3.285e-05, 2.122e-07, -1.947e-06, -1.212e-06)),
    "legLowerR": (0.0703098, (0.0015, -0.0364, 0.0725), (1.135e-04, 9.337e-05, 4.630e-05, 2.399e-07, -1.286e-05, 9.357e-07)),
    "ankleR":    (0.167108, (-0.0235, -0.0368, 0.0474), (4.187e-05, 1.208e-04, 1.089e-04, 3.932e-07, 7.077e-06, 7.978e-07)),
    "footR":     (0.0794462, (-0.0055, -0.0465, 0.0075), (3.584e-05, 6.833e-05, 8.789e-05, -2.187e-07, 9.762e-07, -2.533e-06)),
    "pelvYL":    (0.0270692, (-0.0045, 0.0370, 0.2379), (6.183e-06, 1.502e-05, 1.133e-05, 0.0, -7.335e-07, 0.0)),
    "pelvL":     (0.167108, (-0.0232, 0.0371, 0.2056), (4.188e-05, 1.226e-04, 1.107e-04, 8.114e-07, -7.164e-06, 7.113e-07)),
    "legUpperL": (0.119043, (-0.0043, 0.0367, 0.1565), (1.149e-04, 9.795e-05, 3.285e-05, -2.122e-07, -1.947e-06, 1.212e-06)),
    "legLowerL": (0.0703098, (0.0015, 0.0364, 0.0725), (1.135e-04, 9.337e-05, 4.630e-05, -2.399e-07, -1.286e-05, -9.357e-07)),
    "ankleL":    (0.167108, (-0.0235, 0.0368, 0.0474), (4.187e-05, 1.208e-04, 1.089e-04, -3.932e-07, 7.077e-06, -7.978e-07)),
    "footL":     (0.0794462, (-0.0055, 0.0465, 0.0075), (3.584e-05, 6.833e-05, 8.789e-05, 2.187e-07, 9.762e-07, 2.533e-06)),
}

# joint (Webots motor name, §5.2): (parent, child, anchor world, axis world, lower, upper)
JOINTS = [
    ("ShoulderR", "body", "shoulderR", (0.0000, -0.0820, 0.3417), (0, -1, 0), -3.14, 3.14),
    ("ShoulderL", "body", "shoulderL", (0.0000, 0.0820, 0.3417), (0, 1, 0), -3.14, 2.85),
    ("ArmUpperR", "shoulderR", "armUpperR", (0.0000, -0.0820, 0.3257), (-1, 0, 0), -0.68, 2.30),
    ("ArmUpperL", "shoulderL", "armUpperL", (0.0000, 0.0820, 0.3257), (-1, 0, 0), -2.25, 0.77),
    ("ArmLowerR", "armUpperR", "armLowerR", (0.0160, -0.1244, 0.2833), (0, -0.70710678, 0.70710678), -1.65, 1.16),
    ("ArmLowerL", "armUpperL", "armLowerL", (0.0160, 0.1244, 0.2833), (0, 0.70710678, 0.70710678), -1.18, 1.63),
    ("PelvYR", "body", "pelvYR", (-0.0050, -0.0370, 0.2195), (0, 0, -1), -2.42, 0.66),
    ("PelvYL", "body", "pelvYL", (-0.0050, 0.0370, 0.2195), (0, 0, -1), -0.69, 2.50),
    ("PelvR", "pelvYR", "pelvR", (-0.0050, -0.0370, 0.2195), (-1, 0, 0), -1.01, 1.01),
    ("PelvL", "pelvYL", "pelvL", (-0.0050, 0.0370, 0.2195), (-1, 0, 0), -1.00, 0.93),
    ("LegUpperR", "pelvR", "legUpperR", (-0.0050, -0.0370, 0.2195), (0, 1, 0), -1.77, 0.45),
    ("LegUpperL", "pelvL", "legUpperL", (-0.0050, 0.0370, 0.2195), (0, -1, 0), -0.50, 1.68),
    ("LegLowerR", "legUpperR", "legLowerR", (-0.0050, -0.0370, 0.1265), (0, 1, 0), -0.02, 2.25),
    ("LegLowerL", "legUpperL", "legLowerL", (-0.0050, 0.0370, 0.1265), (0, -1, 0), -2.25, 0.03),
    ("AnkleR", "legLowerR", "ankleR", (-0.0050, -0.0370, 0.0335), (0, -1, 0), -1.24, 1.38),
    ("AnkleL", "legLowerL", "ankleL", (-0.0050, 0.0370, 0.0335), (0, 1, 0), -1.39, 1.22),
    ("FootR", "ankleR", "footR", (-0.0050, -0.0370, 0.0335), (1, 0, 0), -0.68, 1.04),
    ("FootL", "ankleL", "footL", (-0.0050, 0.0370, 0.0335), (1, 0, 0), -1.02, 0.60),
    ("Neck", "body", "neck", (0.0000, 0.0000, 0.3927), (0, 0, 1), -1.81, 1.81),
    ("Head", "neck", "head", (0.0000, 0.0000, 0.3927), (0, -1, 0), -0.36, 0.94),
]

# Collision shapes (§6.2): link, name, centre world, size along the Webots link axes, extra rotation
# of the box in the Webots link frame (axis, angle), Webots link-frame rotation at the zero pose.
R45 = 0.7854
ARM_R = ((-0.357, -0.863, 0.357), 1.7178)
ARM_L = ((0.357, -0.863, -0.357), 1.7178)
BOXES = [
    ("body", "torso_low", (-0.0250, 0.0000, 0.2827), (0.091, 0.1, 0.058), None, None),
    ("body", "torso_mid", (-0.0380, 0.0000, 0.3127), (0.076, 0.114, 0.045), None, None),
    ("body", "torso_top", (-0.0270, 0.0000, 0.3357), (0.076, 0.114, 0.058), ((0, 1, 0), 0.1), None),
    ("body", "torso_front", (0.0280, 0.0000, 0.2997), (0.016, 0.114, 0.046), None, None),
    ("neck", "neck", (0.0000, 0.0000, 0.3837), (0.022, 0.044, 0.043), None, None),
    ("shoulderR", "shoulder", (0.0000, -0.0730, 0.3352), (0.044, 0.027, 0.022), ((1, 0, 0), R45), None),
    ("armUpperR", "upper_arm", (0.0000, -0.0954, 0.3123), (0.04, 0.036, 0.044), None, ((-1, 0, 0), R45)),
    ("armUpperR", "elbow", (0.0030, -0.1244, 0.2833), (0.051, 0.036, 0.036), None, ((-1, 0, 0), R45)),
    ("armLowerR", "forearm", (0.0890, -0.1410, 0.2773), (0.036, 0.027, 0.113), None, ARM_R),
    ("shoulderL", "shoulder", (0.0000, 0.0730, 0.3352), (0.044, 0.027, 0.022), ((1, 0, 0), -R45), None),
    ("armUpperL", "upper_arm", (0.0000, 0.0954, 0.3123), (0.04, 0.036, 0.044), None, ((1, 0, 0), R45)),
    ("armUpperL", "elbow", (0.0030, 0.1244, 0.2833), (0.051, 0.036, 0.036), None, ((1, 0, 0), R45)),
    ("armLowerL", "forearm", (0.0890, 0.1410, 0.2773), (0.036, 0.027, 0.113), None, ARM_L),
    ("pelvYR", "hip_yaw", (-0.0040, -0.0370, 0.2365), (0.05, 0.022, 0.028), None, None),
    ("pelvR", "hip", (-0.0280, -0.0370, 0.2090), (0.077, 0.036, 0.043), None, None),
    ("legUpperR", "thigh", (0.0010, -0.0370, 0.1615), (0.042, 0.053, 0.035), None, None),
    ("legLowerR", "shin_low", (-0.0060, -0.0370, 0.0685), (0.041, 0.064, 0.034), None, None),
    ("legLowerR", "shin_high", (0.0110, -0.0370, 0.1065), (0.027, 0.062, 0.073), ((0, 1, 0), 0.04), None),
    ("ankleR", "ankle", (-0.0255, -0.0370, 0.0435), (0.083, 0.036, 0.045), None, None),
    ("footR", "sole", (-0.0060, -0.0480, 0.0065), (0.105, 0.066, 0.013), None, None),
    ("pelvYL", "hip_yaw", (-0.0040, 0.0370, 0.2365), (0.05, 0.022, 0.028), None, None),
    ("pelvL", "hip", (-0.0280, 0.0370, 0.2090), (0.077, 0.036, 0.043), None, None),
    ("legUpperL", "thigh", (0.0010, 0.0370, 0.1615), (0.042, 0.053, 0.035), None, None),
    ("legLowerL", "shin_low", (-0.0060, 0.0370, 0.0685), (0.041, 0.064, 0.034), None, None),
    ("legLowerL", "shin_high", (0.0110, 0.0370, 0.1065), (0.027, 0.062, 0.073), ((0, 1, 0), 0.04), None),
    ("ankleL", "ankle", (-0.0255, 0.0370, 0.0435), (0.083, 0.036, 0.045), None, None),
    ("footL", "sole", (-0.0060, 0.0480, 0.0065), (0.105, 0.066, 0.013), None, None),
]
# Head: capsule radius 0.042, cylinder length 0.018, centre world (0.0071, 0, 0.4167), its axis along
# the head's fore-aft axis, the head frame pitched 45° down at the zero pose (§6.2).  URDF has no
# capsule, so it is written as a cylinder plus two end spheres (an exact decomposition).
HEAD_CAPSULE = ((0.0071, 0.0, 0.4167), 0.042, 0.018, ((0, 1, 0), R45))

# IMU (§8): accelerometer and gyro positions relative to the torso origin (ROS frame, WB-cur).
SENSORS = [("accelerometer", (-0.010, 0.0, -0.0684)), ("gyro", (0.010, 0.0, -0.0684))]


def rot(axis, angle):
    x, y, z = axis
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(angle), math.sin(angle)
    C = 1 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


IDENT = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]


def rpy(R):
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    pitch = math.asin(max(-1.0, min(1.0, -R[2][0])))
    if abs(math.cos(pitch)) > 1e-9:
        roll = math.atan2(R[2][1], R[2][2])
        yaw = math.atan2(R[1][0], R[0][0])
    else:
        roll = math.atan2(-R[1][2], R[1][1])
        yaw = 0.0
    return roll, pitch, yaw


def fmt(v):
    return " ".join("%.7g" % (0.0 if abs(x) < 1e-12 else x) for x in v)


def origin_of(link):
    if link == "body":
        return (0.0, 0.0, Z0)
    for j in JOINTS:
        if j[2] == link:
            return j[3]
    raise KeyError(link)


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def main(out):
    total = sum(m for m, _, _ in LINKS.values())
    w = out.write
    w('<?xml version="1.0"?>\n')
    w("<!-- ROBOTIS DARwIn-OP, generated by assets/tools/make_urdf.py from docs/darwin-op-model.md.\n")
    w("     Masses, COMs, inertias, joint frames, limits and collision shapes: Webots 8 model (WB-V8) via §4, §5.1,\n")
    w("     §5.2 and §6.2 of that sheet. Frames: x forward, y left, z up; every link frame is world-parallel at\n")
    w("     the zero pose (all servos at 2048) and sits on its joint anchor. Joint axis sign = servo sign (§7).\n")
    w("     The torso origin is 0.3417 m above the soles at the zero pose. Total mass %.5f kg. Do not edit by hand. -->\n" % total)
    w('<robot name="darwin-op">\n')
    for name, (mass, com, inertia) in LINKS.items():
        o = origin_of(name)
        ixx, iyy, izz, ixy, ixz, iyz = inertia
        w('  <link name="%s">\n' % name)
        w('    <inertial>\n      <origin xyz="%s" rpy="0 0 0"/>\n      <mass value="%.7g"/>\n' % (fmt(sub(com, o)), mass))
        w('      <inertia ixx="%.7g" ixy="%.7g" ixz="%.7g" iyy="%.7g" iyz="%.7g" izz="%.7g"/>\n    </inertial>\n'
          % (ixx, ixy, ixz, iyy, iyz, izz))
        for link, cname, centre, size, extra, frame in BOXES:
            if link != name:
                continue
            R = IDENT
            if frame:
                R = rot(*frame)
            if extra:
                R = matmul(R, rot(*extra))
            w('    <collision name="%s">\n      <origin xyz="%s" rpy="%s"/>\n' % (cname, fmt(sub(centre, o)), fmt(rpy(R))))
            w('      <geometry><box size="%s"/></geometry>\n    </collision>\n' % fmt(size))
        if name == "head":
            centre, radius, length, frame = HEAD_CAPSULE
            R = matmul(rot(*frame), rot((0, 1, 0), math.pi / 2))  # capsule z axis -> head fore-aft axis
            c = sub(centre, o)
            w('    <collision name="skull">\n      <origin xyz="%s" rpy="%s"/>\n' % (fmt(c), fmt(rpy(R))))
            w('      <geometry><cylinder radius="%g" length="%g"/></geometry>\n    </collision>\n' % (radius, length))
            ax = matvec(R, [0, 0, 1])
            for k, sgn in (("skull_front", 1), ("skull_back", -1)):
                p = tuple(c[i] + sgn * ax[i] * length / 2 for i in range(3))
                w('    <collision name="%s">\n      <origin xyz="%s" rpy="0 0 0"/>\n' % (k, fmt(p)))
                w('      <geometry><sphere radius="%g"/></geometry>\n    </collision>\n' % radius)
        w("  </link>\n")
    for name, parent, child, anchor, axis, lo, hi in JOINTS:
        w('  <joint name="%s" type="revolute">\n' % name)
        w('    <parent link="%s"/>\n    <child link="%s"/>\n' % (parent, child))
        w('    <origin xyz="%s" rpy="0 0 0"/>\n' % fmt(sub(anchor, origin_of(parent))))
        w('    <axis xyz="%s"/>\n' % fmt(axis))
        # effort = MX-28 stall torque at 12 V, velocity = no-load speed at 12 V (§9)
        w('    <limit lower="%g" upper="%g" effort="2.5" velocity="5.76"/>\n  </joint>\n' % (lo, hi))
    for name, pos in SENSORS:
        w('  <link name="%s"/>\n' % name)
        w('  <joint name="%s_mount" type="fixed">\n    <parent link="body"/>\n    <child link="%s"/>\n' % (name, name))
        w('    <origin xyz="%s" rpy="0 0 0"/>\n  </joint>\n' % fmt(pos))
    w("</robot>\n")


if __name__ == "__main__":
    main(sys.stdout)
