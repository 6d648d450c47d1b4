<?xml version="1.0"?>
<!--
  Four-axis SCARA (RRPR), written for LM. Kinematics from the Adept Cobra
  600 of Corke's Robotics Toolbox (mdl_cobra600: shoulder height 0.387 m,
  arms 0.325 m and 0.275 m, quill stroke 0.210 m); joint ranges ±105°,
  ±150°, ±360° as published for the Cobra 600 (the toolbox model has ±50°
  and ±88°, its hard stops).
  Masses and inertias are estimates (uniform boxes and cylinders of the
  collision geometry); see docs/decisions-robot.md.
  The quill moves down (axis −z) and the flange frame's z points down.
  Units: m, rad, kg, kg m^2, N, N m.
-->
<robot name="scara">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.35"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="arm1"/>
    <origin xyz="0 0 0.387" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8325957145940461" upper="1.8325957145940461" effort="100" velocity="3.0"/>
  </joint>

  <link name="arm1">
    <inertial>
      <origin xyz="0.1625 0 0" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.016266666666666665" ixy="0" ixz="0" iyy="0.12708333333333333" iyz="0" izz="0.13001666666666664"/>
    </inertial>
    <collision>
      <origin xyz="0.1625 0 0" rpy="0 0 0"/>
      <geometry><box size="0.425 0.12 0.1"/></geometry>
    </collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0.325 0 0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="50" velocity="3.0"/>
  </joint>

  <link name="arm2">
    <inertial>
      <origin xyz="0.1375 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0068333333333333345" ixy="0" ixz="0" iyy="0.05517708333333333" iyz="0" izz="0.056677083333333336"/>
    </inertial>
    <collision>
      <origin xyz="0.1375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.355 0.1 0.08"/></geometry>
    </collision>
  </link>

  <joint name="quill" type="prismatic">
    <parent link="arm2"/>
    <child link="quill_link"/>
    <origin xyz="0.275 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.21" effort="200" velocity="0.5"/>
  </joint>

  <link name="quill_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0154625" ixy="0" ixz="0" iyy="0.0154625" iyz="0" izz="0.0003"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.35"/></geometry>
    </collision>
  </link>

  <joint name="wrist" type="revolute">
    <parent link="quill_link"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.18" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10" velocity="6.0"/>
  </joint>

  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00019" ixy="0" ixz="0" iyy="0.00019" iyz="0" izz="0.00032"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
    </collision>
  </link>
</robot>
