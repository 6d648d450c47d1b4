<?xml version="1.0"?>
<!--
  Unimation PUMA 560, written for LM from published parameters:
  the standard-DH model of Corke's Robotics Toolbox (Puma560(): d, a, alpha,
  joint limits, link masses, centres of mass and inertias about them), with
  d1 = 26.45 in = 0.67183 m from the mounting surface to the shoulder axis.

  Frames: link i is DH frame i-1 turned by q_i about its z axis, so that the
  joint i+1 origin is the fixed DH part Tz(d_i) Tx(a_i) Rx(alpha_i) of link i
  and link6 is DH frame 6 (the flange, at the wrist centre: d6 = a6 = 0).
  Inertials: the toolbox gives r_i and I_i in DH frame i; here they are
  moved into link i's frame (origin = D_i r_i, rpy = (alpha_i, 0, 0)).
  Efforts are the joint torque limits commonly quoted for the PUMA 560 and
  velocities are chosen (the toolbox gives neither); see
  docs/decisions-robot.md. Collision geometry is a coarse hull of each link.
  Units: m, rad, kg, kg m^2, N m (URDF); LM converts to mm on load.
-->
<robot name="puma560">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.55"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="97.6" velocity="2.5"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.67183" rpy="1.5707963267948966 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.67183" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.67183" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="186.4" velocity="2.5"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
    <collision>
      <origin xyz="0.2159 0 0.23" rpy="0 0 0"/>
      <geometry><box size="0.56 0.12 0.07"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="89.4" velocity="2.5"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0 0.07 0.16415" rpy="-1.5707963267948966 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/>
    </inertial>
    <collision>
      <origin xyz="0.0203 0.14 0.15005" rpy="0 0 0"/>
      <geometry><box size="0.08 0.36 0.08"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="24.2" velocity="5.0"/>
  </joint>

  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0018"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.355" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </collision>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="20.1" velocity="5.0"/>
  </joint>

  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="21.3" velocity="5.0"/>
  </joint>

  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00004"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.02"/></geometry>
    </collision>
  </link>
</robot>
