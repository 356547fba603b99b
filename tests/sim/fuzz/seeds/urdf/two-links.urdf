<?xml version="1.0"?>
<robot name="two">
  <link name="trunk">
    <inertial><origin xyz="0 0 0.01" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision name="body"><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.2"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="trunk"/><child link="leg"/>
    <origin xyz="0 0.03 -0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2.5" velocity="5.6"/>
  </joint>
  <link name="leg">
    <inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="sole"><geometry><cylinder radius="0.02" length="0.1"/></geometry></collision>
    <collision name="ball"><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="imu_fixed" type="fixed"><parent link="trunk"/><child link="imu"/><origin xyz="0 0 0.05"/></joint>
  <link name="imu"/>
</robot>
