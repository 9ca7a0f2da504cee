<?xml version="1.0"?>
<!--
  Parallel-jaw gripper written by and for warpgrasp (Apache-2.0): the proportions of a common two-finger
  gripper with an 8 cm stroke (two prismatic fingers of 0-40 mm each, the second a mimic of the first),
  built from URDF box primitives with inertias computed from those boxes. See README.md in this folder.
-->
<robot name="parallel_jaw">
  <material name="pj_body">
    <color rgba="0.85 0.85 0.87 1"/>
  </material>
  <material name="pj_finger">
    <color rgba="0.20 0.20 0.22 1"/>
  </material>
  <link name="pj_hand">
    <inertial>
      <origin xyz="0 0 0.033" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.002797" ixy="0" ixz="0" iyy="0.000506" iyz="0" izz="0.002773"/>
    </inertial>
    <visual name="pj_hand_v0">
      <origin xyz="0 0 0.033" rpy="0 0 0"/>
      <geometry>
        <box size="0.063 0.204 0.066"/>
      </geometry>
      <material name="pj_body"/>
    </visual>
    <collision name="pj_hand_c0">
      <origin xyz="0 0 0.033" rpy="0 0 0"/>
      <geometry>
        <box size="0.063 0.204 0.066"/>
      </geometry>
    </collision>
  </link>
  <link name="pj_left_finger">
    <inertial>
      <origin xyz="0 0.007 0.027" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.89e-06" ixy="0" ixz="0" iyy="4.15e-06" iyz="0" izz="7.45e-07"/>
    </inertial>
    <visual name="pj_left_finger_v0">
      <origin xyz="0 0.007 0.027" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.014 0.054"/>
      </geometry>
      <material name="pj_finger"/>
    </visual>
    <collision name="pj_left_finger_c0">
      <origin xyz="0 0.007 0.027" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.014 0.054"/>
      </geometry>
    </collision>
  </link>
  <link name="pj_right_finger">
    <inertial>
      <origin xyz="0 -0.007 0.027" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.89e-06" ixy="0" ixz="0" iyy="4.15e-06" iyz="0" izz="7.45e-07"/>
    </inertial>
    <visual name="pj_right_finger_v0">
      <origin xyz="0 -0.007 0.027" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.014 0.054"/>
      </geometry>
      <material name="pj_finger"/>
    </visual>
    <collision name="pj_right_finger_c0">
      <origin xyz="0 -0.007 0.027" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.014 0.054"/>
      </geometry>
    </collision>
  </link>
  <joint name="pj_finger_joint1" type="prismatic">
    <parent link="pj_hand"/>
    <child link="pj_left_finger"/>
    <origin xyz="0 0 0.066" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="70" velocity="0.2"/>
  </joint>
  <joint name="pj_finger_joint2" type="prismatic">
    <parent link="pj_hand"/>
    <child link="pj_right_finger"/>
    <origin xyz="0 0 0.066" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="70" velocity="0.2"/>
    <mimic joint="pj_finger_joint1" multiplier="1" offset="0"/>
  </joint>
</robot>
