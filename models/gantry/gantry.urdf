<?xml version="1.0"?>
<!--
  Three-axis gantry with a wrist (PPPR), written for LM after the thesis'
  AUTOMATA cartesian robot (ch. 5: four degrees of freedom, a force
  sensor). The thesis gives no dimensions: strokes, masses and inertias are
  ours (uniform boxes and cylinders of the collision geometry); see
  docs/decisions-robot.md. The base frame is on the floor at the corner of
  the working area; the quill moves down (axis −z) and the flange frame's
  z points down. Units: m, rad, kg, kg m^2, N, N m.
-->
<robot name="gantry">
  <link name="base_link">
    <collision>
      <origin xyz="0.5 -0.1 0.76" rpy="0 0 0"/>
      <geometry><box size="1.3 0.08 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.5 0.7 0.76" rpy="0 0 0"/>
      <geometry><box size="1.3 0.08 0.08"/></geometry>
    </collision>
  </link>

  <joint name="x" type="prismatic">
    <parent link="base_link"/>
    <child link="bridge"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.0" effort="500" velocity="0.5"/>
  </joint>

  <link name="bridge">
    <inertial>
      <origin xyz="0 0.3 0.1" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="3.046875" ixy="0" ixz="0" iyy="0.076875" iyz="0" izz="3.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0.3 0.1" rpy="0 0 0"/>
      <geometry><box size="0.12 1.2 0.15"/></geometry>
    </collision>
  </link>

  <joint name="y" type="prismatic">
    <parent link="bridge"/>
    <child link="carriage"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.6" effort="300" velocity="0.5"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.03125" ixy="0" ixz="0" iyy="0.03125" iyz="0" izz="0.04"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.15"/></geometry>
    </collision>
  </link>

  <joint name="z" type="prismatic">
    <parent link="carriage"/>
    <child link="quill"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.35" effort="200" velocity="0.3"/>
  </joint>

  <link name="quill">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.08546666666666666" ixy="0" ixz="0" iyy="0.08546666666666666" iyz="0" izz="0.004266666666666667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.5"/></geometry>
    </collision>
  </link>

  <joint name="r" type="revolute">
    <parent link="quill"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.35" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="10" velocity="4.0"/>
  </joint>

  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00026666666666666666" ixy="0" ixz="0" iyy="0.00026666666666666666" iyz="0" izz="0.0004"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </collision>
  </link>
</robot>
