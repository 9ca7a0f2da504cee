<?xml version="1.0"?>
<!--
  Schunk SVH five-finger hand (right), written by and for warpgrasp.
  Kinematics (link tree, link/joint names, joint origins, axes, limits, mimic couplings, effort,
  velocity and link masses) are the numbers of the public svh.urdf.xacro (side=1, name=right_hand) of
  https://github.com/SCHUNK-SE-Co-KG/schunk_svh_ros_driver (commit 854e85517b48f41b22e230f1210f61ccbd01d571).
  right_hand_j5 is fixed, as in that version (the older FZI release made it a mimic of Thumb_Opposition).
  All geometry (visual and collision) is warpgrasp's own: URDF box and cylinder primitives fitted to the
  real link shapes; inertias are computed from that geometry.  Geometry: Apache-2.0 (warpgrasp).
  See README.md in this folder.
-->
<robot name="schunk_svh_right">
  <material name="svh_flange_grey">
    <color rgba="0.45 0.45 0.47 1"/>
  </material>
  <material name="svh_palm_silver">
    <color rgba="0.80 0.80 0.82 1"/>
  </material>
  <material name="svh_link_black">
    <color rgba="0.16 0.16 0.17 1"/>
  </material>
  <material name="svh_tip_grey">
    <color rgba="0.30 0.30 0.32 1"/>
  </material>
  <link name="right_hand_base_link">
    <inertial>
      <origin xyz="-0.0002 -0.0002 0.0223" rpy="0 0 0"/>
      <mass value="0.57743"/>
      <inertia ixx="0.0003825" ixy="0" ixz="0" iyy="0.0003825" iyz="0" izz="0.0005718"/>
    </inertial>
    <visual name="right_hand_base_link_v0">
      <origin xyz="-0.0002 -0.0002 0.0224" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0445" length="0.0448"/>
      </geometry>
      <material name="svh_flange_grey"/>
    </visual>
    <collision name="right_hand_base_link_c0">
      <origin xyz="-0.0002 -0.0002 0.0224" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0445" length="0.0448"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_d">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_h">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_d2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_e1">
    <inertial>
      <origin xyz="-0.00504 0.00909 0.05387" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1.297e-05" ixy="-1.525e-07" ixz="1.058e-06" iyy="1.331e-05" iyz="1.17e-06" izz="4.381e-06"/>
    </inertial>
    <visual name="right_hand_e1_v0">
      <origin xyz="-0.0041 0.0103 0.0423" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0276" length="0.0845"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e1_v1">
      <origin xyz="-0.0109 0.0018 0.0896" rpy="0 0 0"/>
      <geometry>
        <box size="0.0473 0.0355 0.0609"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e1_v2">
      <origin xyz="0.0238 0.0103 0.0262" rpy="0 0 0"/>
      <geometry>
        <box size="0.0085 0.0321 0.0524"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e1_v3">
      <origin xyz="-0.0066 0.0331 0.0245" rpy="0 0 0"/>
      <geometry>
        <box size="0.0423 0.0135 0.0423"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e1_v4">
      <origin xyz="0.017 0.0289 0.022" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0039" length="0.044"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <collision name="right_hand_e1_c0">
      <origin xyz="-0.0041 0.0103 0.0423" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0276" length="0.0845"/>
      </geometry>
    </collision>
    <collision name="right_hand_e1_c1">
      <origin xyz="-0.0109 0.0018 0.0896" rpy="0 0 0"/>
      <geometry>
        <box size="0.0473 0.0355 0.0609"/>
      </geometry>
    </collision>
    <collision name="right_hand_e1_c2">
      <origin xyz="0.0238 0.0103 0.0262" rpy="0 0 0"/>
      <geometry>
        <box size="0.0085 0.0321 0.0524"/>
      </geometry>
    </collision>
    <collision name="right_hand_e1_c3">
      <origin xyz="-0.0066 0.0331 0.0245" rpy="0 0 0"/>
      <geometry>
        <box size="0.0423 0.0135 0.0423"/>
      </geometry>
    </collision>
    <collision name="right_hand_e1_c4">
      <origin xyz="0.017 0.0289 0.022" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0039" length="0.044"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_e2">
    <inertial>
      <origin xyz="0.01264 -0.00515 0.0289" rpy="0 0 0"/>
      <mass value="0.46184"/>
      <inertia ixx="0.0002414" ixy="-6.799e-06" ixz="-3.114e-06" iyy="0.0002431" iyz="2.788e-05" izz="9.333e-05"/>
    </inertial>
    <visual name="right_hand_e2_v0">
      <origin xyz="0.0124 -0.0042 0.0247" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0158" length="0.0594"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v1">
      <origin xyz="0.0112 -0.0122 0.0383" rpy="0 0 0"/>
      <geometry>
        <box size="0.0371 0.0161 0.0594"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v2">
      <origin xyz="0.0167 0.0125 0.0098" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0091" length="0.0272"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v3">
      <origin xyz="0.0322 -0.0122 0.0501" rpy="0 0 0"/>
      <geometry>
        <box size="0.0049 0.0161 0.026"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v4">
      <origin xyz="0.0075 -0.0023 -0.0075" rpy="0 0 0"/>
      <geometry>
        <box size="0.0148 0.021 0.0049"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v5">
      <origin xyz="0.018 0.0051 0.0272" rpy="0 0 0"/>
      <geometry>
        <box size="0.0235 0.0186 0.0272"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v6">
      <origin xyz="0.005 -0.0153 0.0569" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0064" length="0.0371"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <visual name="right_hand_e2_v7">
      <origin xyz="-0.0006 -0.0116 0.0018" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0081" length="0.0136"/>
      </geometry>
      <material name="svh_palm_silver"/>
    </visual>
    <collision name="right_hand_e2_c0">
      <origin xyz="0.0124 -0.0042 0.0247" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0158" length="0.0594"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c1">
      <origin xyz="0.0112 -0.0122 0.0383" rpy="0 0 0"/>
      <geometry>
        <box size="0.0371 0.0161 0.0594"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c2">
      <origin xyz="0.0167 0.0125 0.0098" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0091" length="0.0272"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c3">
      <origin xyz="0.0322 -0.0122 0.0501" rpy="0 0 0"/>
      <geometry>
        <box size="0.0049 0.0161 0.026"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c4">
      <origin xyz="0.0075 -0.0023 -0.0075" rpy="0 0 0"/>
      <geometry>
        <box size="0.0148 0.021 0.0049"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c5">
      <origin xyz="0.018 0.0051 0.0272" rpy="0 0 0"/>
      <geometry>
        <box size="0.0235 0.0186 0.0272"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c6">
      <origin xyz="0.005 -0.0153 0.0569" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0064" length="0.0371"/>
      </geometry>
    </collision>
    <collision name="right_hand_e2_c7">
      <origin xyz="-0.0006 -0.0116 0.0018" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0081" length="0.0136"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_e3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_e">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_e4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_e5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_z">
    <inertial>
      <origin xyz="0.00004 0.00038 0.04035" rpy="0 0 0"/>
      <mass value="0.0739"/>
      <inertia ixx="9.951e-06" ixy="-2.05e-08" ixz="1.773e-07" iyy="1.68e-05" iyz="3.224e-07" izz="1.171e-05"/>
    </inertial>
    <visual name="right_hand_z_v0">
      <origin xyz="0.0005 0.001 0.0285" rpy="0 0 0"/>
      <geometry>
        <box size="0.0226 0.0195 0.005"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v1">
      <origin xyz="-0.0127 0.0001 0.0464" rpy="0 0 0"/>
      <geometry>
        <box size="0.005 0.0189 0.0245"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v2">
      <origin xyz="0.0125 0.0001 0.0448" rpy="0 0 0"/>
      <geometry>
        <box size="0.005 0.0176 0.0277"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v3">
      <origin xyz="0.0122 0.0101 0.0458" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0025 0.0132"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v4">
      <origin xyz="0.0122 -0.01 0.0527" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0025 0.0107"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v5">
      <origin xyz="-0.0123 0.0105 0.0467" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0019 0.0113"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v6">
      <origin xyz="-0.0123 -0.0103 0.0527" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0019 0.0107"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_z_v7">
      <origin xyz="-0.0117 0.0001 0.0338" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0074" length="0.0031"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_z_c0">
      <origin xyz="0.0005 0.001 0.0285" rpy="0 0 0"/>
      <geometry>
        <box size="0.0226 0.0195 0.005"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c1">
      <origin xyz="-0.0127 0.0001 0.0464" rpy="0 0 0"/>
      <geometry>
        <box size="0.005 0.0189 0.0245"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c2">
      <origin xyz="0.0125 0.0001 0.0448" rpy="0 0 0"/>
      <geometry>
        <box size="0.005 0.0176 0.0277"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c3">
      <origin xyz="0.0122 0.0101 0.0458" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0025 0.0132"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c4">
      <origin xyz="0.0122 -0.01 0.0527" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0025 0.0107"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c5">
      <origin xyz="-0.0123 0.0105 0.0467" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0019 0.0113"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c6">
      <origin xyz="-0.0123 -0.0103 0.0527" rpy="0 0 0"/>
      <geometry>
        <box size="0.0044 0.0019 0.0107"/>
      </geometry>
    </collision>
    <collision name="right_hand_z_c7">
      <origin xyz="-0.0117 0.0001 0.0338" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0074" length="0.0031"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_virtual_a">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
  <link name="right_hand_a">
    <inertial>
      <origin xyz="0.02414 0.00084 -0.00001" rpy="0 0 0"/>
      <mass value="0.41222"/>
      <inertia ixx="4.123e-05" ixy="3.55e-06" ixz="0" iyy="0.00018" iyz="0" izz="0.0001929"/>
    </inertial>
    <visual name="right_hand_a_v0">
      <origin xyz="0.0247 0.0006 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0692 0.0282 0.0182"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_a_v1">
      <origin xyz="0.0238 0.0006 -0.0109" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.0228 0.0036"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_a_v2">
      <origin xyz="0.0238 0.0006 0.0109" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.0228 0.0036"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_a_v3">
      <origin xyz="-0.0117 0.0051 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0036 0.0137 0.0164"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_a_v4">
      <origin xyz="0.0006 0.0161 0" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.008" length="0.0027"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_a_v5">
      <origin xyz="0.0607 0.0001 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0027"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_a_c0">
      <origin xyz="0.0247 0.0006 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0692 0.0282 0.0182"/>
      </geometry>
    </collision>
    <collision name="right_hand_a_c1">
      <origin xyz="0.0238 0.0006 -0.0109" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.0228 0.0036"/>
      </geometry>
    </collision>
    <collision name="right_hand_a_c2">
      <origin xyz="0.0238 0.0006 0.0109" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.0228 0.0036"/>
      </geometry>
    </collision>
    <collision name="right_hand_a_c3">
      <origin xyz="-0.0117 0.0051 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0036 0.0137 0.0164"/>
      </geometry>
    </collision>
    <collision name="right_hand_a_c4">
      <origin xyz="0.0006 0.0161 0" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.008" length="0.0027"/>
      </geometry>
    </collision>
    <collision name="right_hand_a_c5">
      <origin xyz="0.0607 0.0001 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0027"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_b">
    <inertial>
      <origin xyz="0.00974 -0.00046 -0.00009" rpy="0 0 0"/>
      <mass value="0.08224"/>
      <inertia ixx="7.275e-06" ixy="1.04e-07" ixz="-2.433e-08" iyy="1.578e-05" iyz="0" izz="1.442e-05"/>
    </inertial>
    <visual name="right_hand_b_v0">
      <origin xyz="0.0086 -0.0007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0377 0.0195 0.0237"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_b_v1">
      <origin xyz="0.031 0 -0.0001" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0056" length="0.0195"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_b_v2">
      <origin xyz="0.0038 0 0.0128" rpy="0 0 0"/>
      <geometry>
        <box size="0.0223 0.0153 0.0021"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_b_v3">
      <origin xyz="0.0031 0 -0.013" rpy="0 0 0"/>
      <geometry>
        <box size="0.0209 0.0153 0.0021"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_b_v4">
      <origin xyz="0.0045 0.0101 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0209 0.0021 0.0223"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_b_v5">
      <origin xyz="0.0083 -0.0115 -0.0001" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0103" length="0.0021"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_b_c0">
      <origin xyz="0.0086 -0.0007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0377 0.0195 0.0237"/>
      </geometry>
    </collision>
    <collision name="right_hand_b_c1">
      <origin xyz="0.031 0 -0.0001" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0056" length="0.0195"/>
      </geometry>
    </collision>
    <collision name="right_hand_b_c2">
      <origin xyz="0.0038 0 0.0128" rpy="0 0 0"/>
      <geometry>
        <box size="0.0223 0.0153 0.0021"/>
      </geometry>
    </collision>
    <collision name="right_hand_b_c3">
      <origin xyz="0.0031 0 -0.013" rpy="0 0 0"/>
      <geometry>
        <box size="0.0209 0.0153 0.0021"/>
      </geometry>
    </collision>
    <collision name="right_hand_b_c4">
      <origin xyz="0.0045 0.0101 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0209 0.0021 0.0223"/>
      </geometry>
    </collision>
    <collision name="right_hand_b_c5">
      <origin xyz="0.0083 -0.0115 -0.0001" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0103" length="0.0021"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_c">
    <inertial>
      <origin xyz="0.00935 0.00081 -0.00009" rpy="0 0 0"/>
      <mass value="0.06198"/>
      <inertia ixx="2.558e-06" ixy="1.165e-08" ixz="0" iyy="5.845e-06" iyz="0" izz="5.874e-06"/>
    </inertial>
    <visual name="right_hand_c_v0">
      <origin xyz="0.0094 0.0006 -0.0002" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0084" length="0.029"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v1">
      <origin xyz="0.0253 0.0003 0.0001" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0057" length="0.0027"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v2">
      <origin xyz="-0.0062 0.0001 0.0001" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0058" length="0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v3">
      <origin xyz="0.0059 -0.0072 -0.0002" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0063" length="0.0032"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v4">
      <origin xyz="0.007 0.0084 -0.0007" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0069" length="0.0043"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v5">
      <origin xyz="0.0108 0.0003 0.0079" rpy="0 0 0"/>
      <geometry>
        <box size="0.0145 0.0108 0.0027"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v6">
      <origin xyz="0.011 0.0009 -0.0083" rpy="0 0 0"/>
      <geometry>
        <box size="0.0118 0.0108 0.0027"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_c_v7">
      <origin xyz="0.0084 0.0062 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0172 0.0043 0.0043"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <collision name="right_hand_c_c0">
      <origin xyz="0.0094 0.0006 -0.0002" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0084" length="0.029"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c1">
      <origin xyz="0.0253 0.0003 0.0001" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0057" length="0.0027"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c2">
      <origin xyz="-0.0062 0.0001 0.0001" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0058" length="0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c3">
      <origin xyz="0.0059 -0.0072 -0.0002" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0063" length="0.0032"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c4">
      <origin xyz="0.007 0.0084 -0.0007" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0069" length="0.0043"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c5">
      <origin xyz="0.0108 0.0003 0.0079" rpy="0 0 0"/>
      <geometry>
        <box size="0.0145 0.0108 0.0027"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c6">
      <origin xyz="0.011 0.0009 -0.0083" rpy="0 0 0"/>
      <geometry>
        <box size="0.0118 0.0108 0.0027"/>
      </geometry>
    </collision>
    <collision name="right_hand_c_c7">
      <origin xyz="0.0084 0.0062 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0172 0.0043 0.0043"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_virtual_l">
    <inertial>
      <origin xyz="0.00027 -0.00002 0.00163" rpy="0 0 0"/>
      <mass value="0.02383"/>
      <inertia ixx="1.454e-06" ixy="1.934e-09" ixz="-1.069e-07" iyy="1.186e-06" iyz="4.443e-09" izz="1.319e-06"/>
    </inertial>
    <visual name="right_hand_virtual_l_v0">
      <origin xyz="0.0004 -0.0001 0.0017" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v1">
      <origin xyz="-0.004 0.0002 -0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0186 0.0065"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v2">
      <origin xyz="-0.0001 -0.0001 0.0112" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0052" length="0.0037"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v3">
      <origin xyz="0.0083 -0.0001 0.0047" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0126 0.0084"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v4">
      <origin xyz="0.0004 0.0104 0.001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0084 0.0009 0.0149"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v5">
      <origin xyz="0.0004 -0.0105 0.001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0149"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_l_v6">
      <origin xyz="0.0058 0.0002 0.0096" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0112"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_virtual_l_c0">
      <origin xyz="0.0004 -0.0001 0.0017" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c1">
      <origin xyz="-0.004 0.0002 -0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0186 0.0065"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c2">
      <origin xyz="-0.0001 -0.0001 0.0112" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0052" length="0.0037"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c3">
      <origin xyz="0.0083 -0.0001 0.0047" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0126 0.0084"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c4">
      <origin xyz="0.0004 0.0104 0.001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0084 0.0009 0.0149"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c5">
      <origin xyz="0.0004 -0.0105 0.001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0149"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_l_c6">
      <origin xyz="0.0058 0.0002 0.0096" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0112"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_l">
    <inertial>
      <origin xyz="0.02723 0.00033 0.00013" rpy="0 0 0"/>
      <mass value="0.13003"/>
      <inertia ixx="4.793e-06" ixy="-2.734e-07" ixz="-3.931e-08" iyy="3.365e-05" iyz="0" izz="3.484e-05"/>
    </inertial>
    <visual name="right_hand_l_v0">
      <origin xyz="0.0308 0.0004 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0438 0.0175 0.0131"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_l_v1">
      <origin xyz="0.0027 -0.0005 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0125 0.0106 0.0119"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_l_v2">
      <origin xyz="0.054 -0.0002 -0.004" rpy="0 0 0"/>
      <geometry>
        <box size="0.0025 0.01 0.0038"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_l_v3">
      <origin xyz="0.054 -0.0002 0.0041" rpy="0 0 0"/>
      <geometry>
        <box size="0.0025 0.01 0.0038"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_l_v4">
      <origin xyz="-0.0048 0.0035 -0.0002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.0088"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_l_c0">
      <origin xyz="0.0308 0.0004 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0438 0.0175 0.0131"/>
      </geometry>
    </collision>
    <collision name="right_hand_l_c1">
      <origin xyz="0.0027 -0.0005 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0125 0.0106 0.0119"/>
      </geometry>
    </collision>
    <collision name="right_hand_l_c2">
      <origin xyz="0.054 -0.0002 -0.004" rpy="0 0 0"/>
      <geometry>
        <box size="0.0025 0.01 0.0038"/>
      </geometry>
    </collision>
    <collision name="right_hand_l_c3">
      <origin xyz="0.054 -0.0002 0.0041" rpy="0 0 0"/>
      <geometry>
        <box size="0.0025 0.01 0.0038"/>
      </geometry>
    </collision>
    <collision name="right_hand_l_c4">
      <origin xyz="-0.0048 0.0035 -0.0002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.0088"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_p">
    <inertial>
      <origin xyz="0.01256 -0.00019 0.00003" rpy="0 0 0"/>
      <mass value="0.03264"/>
      <inertia ixx="1.387e-06" ixy="2.688e-08" ixz="-1.367e-08" iyy="4.069e-06" iyz="0" izz="3.679e-06"/>
    </inertial>
    <visual name="right_hand_p_v0">
      <origin xyz="0.0135 -0.0002 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.032 0.0125 0.018"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_p_v1">
      <origin xyz="0.0125 0.0068 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.019 0.0015 0.013"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_p_v2">
      <origin xyz="0.0032 0 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0175 0.009 0.0195"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_p_v3">
      <origin xyz="0.0147 -0.0072 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0215 0.0015 0.0115"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_p_v4">
      <origin xyz="0.0302 0.0003 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0015 0.0065 0.0165"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_p_c0">
      <origin xyz="0.0135 -0.0002 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.032 0.0125 0.018"/>
      </geometry>
    </collision>
    <collision name="right_hand_p_c1">
      <origin xyz="0.0125 0.0068 0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.019 0.0015 0.013"/>
      </geometry>
    </collision>
    <collision name="right_hand_p_c2">
      <origin xyz="0.0032 0 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0175 0.009 0.0195"/>
      </geometry>
    </collision>
    <collision name="right_hand_p_c3">
      <origin xyz="0.0147 -0.0072 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0215 0.0015 0.0115"/>
      </geometry>
    </collision>
    <collision name="right_hand_p_c4">
      <origin xyz="0.0302 0.0003 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0015 0.0065 0.0165"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_t">
    <inertial>
      <origin xyz="0.01101 0.00018 0" rpy="0 0 0"/>
      <mass value="0.0324"/>
      <inertia ixx="9.17e-07" ixy="-2.815e-08" ixz="0" iyy="1.618e-06" iyz="0" izz="1.635e-06"/>
    </inertial>
    <visual name="right_hand_t_v0">
      <origin xyz="0.0119 0.0003 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v1">
      <origin xyz="0.0205 0.0001 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0018"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v4">
      <origin xyz="0 0.0047 -0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v5">
      <origin xyz="0 0.0047 0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v6">
      <origin xyz="-0.0048 0.0001 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.0075"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_t_v7">
      <origin xyz="-0.0046 -0.0002 0.004" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.007"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <collision name="right_hand_t_c0">
      <origin xyz="0.0119 0.0003 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c1">
      <origin xyz="0.0205 0.0001 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0018"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c4">
      <origin xyz="0 0.0047 -0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c5">
      <origin xyz="0 0.0047 0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c6">
      <origin xyz="-0.0048 0.0001 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.0075"/>
      </geometry>
    </collision>
    <collision name="right_hand_t_c7">
      <origin xyz="-0.0046 -0.0002 0.004" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.007"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_virtual_k">
    <inertial>
      <origin xyz="0.00026 -0.00003 0.00154" rpy="0 0 0"/>
      <mass value="0.02377"/>
      <inertia ixx="1.463e-06" ixy="0" ixz="-1.042e-07" iyy="1.18e-06" iyz="2.072e-09" izz="1.325e-06"/>
    </inertial>
    <visual name="right_hand_virtual_k_v0">
      <origin xyz="0.0004 -0.0001 0.0016" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v1">
      <origin xyz="-0.004 0.0001 -0.0056" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0186 0.0065"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v2">
      <origin xyz="-0.0001 -0.0001 0.0112" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0052" length="0.0037"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v3">
      <origin xyz="0.0083 -0.0001 0.0046" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0126 0.0084"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v4">
      <origin xyz="0.0004 0.0104 0.0009" rpy="0 0 0"/>
      <geometry>
        <box size="0.0084 0.0009 0.0149"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v5">
      <origin xyz="0.0004 -0.0106 0.0007" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_k_v6">
      <origin xyz="0.0057 0.0001 0.0095" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0112"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_virtual_k_c0">
      <origin xyz="0.0004 -0.0001 0.0016" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c1">
      <origin xyz="-0.004 0.0001 -0.0056" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0186 0.0065"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c2">
      <origin xyz="-0.0001 -0.0001 0.0112" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0052" length="0.0037"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c3">
      <origin xyz="0.0083 -0.0001 0.0046" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0126 0.0084"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c4">
      <origin xyz="0.0004 0.0104 0.0009" rpy="0 0 0"/>
      <geometry>
        <box size="0.0084 0.0009 0.0149"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c5">
      <origin xyz="0.0004 -0.0106 0.0007" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_k_c6">
      <origin xyz="0.0057 0.0001 0.0095" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0112"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_k">
    <inertial>
      <origin xyz="0.02829 0.00052 0.0002" rpy="0 0 0"/>
      <mass value="0.13474"/>
      <inertia ixx="5.071e-06" ixy="-3.244e-07" ixz="0" iyy="3.781e-05" iyz="0" izz="3.907e-05"/>
    </inertial>
    <visual name="right_hand_k_v0">
      <origin xyz="0.0318 0.0006 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0455 0.0177 0.0133"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_k_v1">
      <origin xyz="0.0028 -0.0004 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0126 0.0107 0.012"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_k_v2">
      <origin xyz="0.0562 -0.0001 0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0032 0.0101 0.0044"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_k_v3">
      <origin xyz="0.0562 -0.0001 -0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0032 0.0101 0.0038"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_k_v4">
      <origin xyz="-0.0045 0.0034 0.0002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0019" length="0.0095"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_k_c0">
      <origin xyz="0.0318 0.0006 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0455 0.0177 0.0133"/>
      </geometry>
    </collision>
    <collision name="right_hand_k_c1">
      <origin xyz="0.0028 -0.0004 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0126 0.0107 0.012"/>
      </geometry>
    </collision>
    <collision name="right_hand_k_c2">
      <origin xyz="0.0562 -0.0001 0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0032 0.0101 0.0044"/>
      </geometry>
    </collision>
    <collision name="right_hand_k_c3">
      <origin xyz="0.0562 -0.0001 -0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0032 0.0101 0.0038"/>
      </geometry>
    </collision>
    <collision name="right_hand_k_c4">
      <origin xyz="-0.0045 0.0034 0.0002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0019" length="0.0095"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_o">
    <inertial>
      <origin xyz="0.01558 -0.00012 0.00005" rpy="0 0 0"/>
      <mass value="0.0422"/>
      <inertia ixx="1.795e-06" ixy="2.949e-08" ixz="-3.631e-08" iyy="6.719e-06" iyz="0" izz="6.276e-06"/>
    </inertial>
    <visual name="right_hand_o_v0">
      <origin xyz="0.0168 -0.0001 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0372 0.0126 0.0178"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_o_v1">
      <origin xyz="0.0152 0.007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0225 0.0016 0.012"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_o_v2">
      <origin xyz="0.0042 -0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0194 0.0094 0.0194"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_o_v3">
      <origin xyz="0.0176 -0.0072 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0272 0.0016 0.0115"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_o_v4">
      <origin xyz="0.0362 0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0016 0.0068 0.0162"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_o_c0">
      <origin xyz="0.0168 -0.0001 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0372 0.0126 0.0178"/>
      </geometry>
    </collision>
    <collision name="right_hand_o_c1">
      <origin xyz="0.0152 0.007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0225 0.0016 0.012"/>
      </geometry>
    </collision>
    <collision name="right_hand_o_c2">
      <origin xyz="0.0042 -0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0194 0.0094 0.0194"/>
      </geometry>
    </collision>
    <collision name="right_hand_o_c3">
      <origin xyz="0.0176 -0.0072 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0272 0.0016 0.0115"/>
      </geometry>
    </collision>
    <collision name="right_hand_o_c4">
      <origin xyz="0.0362 0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0016 0.0068 0.0162"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_s">
    <inertial>
      <origin xyz="0.01086 0.00018 -0.00001" rpy="0 0 0"/>
      <mass value="0.03239"/>
      <inertia ixx="9.182e-07" ixy="-2.67e-08" ixz="-5.292e-09" iyy="1.635e-06" iyz="0" izz="1.654e-06"/>
    </inertial>
    <visual name="right_hand_s_v0">
      <origin xyz="0.0119 0.0003 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v4">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v5">
      <origin xyz="0 0.0047 0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v6">
      <origin xyz="-0.0048 0 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.0075"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_s_v7">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <collision name="right_hand_s_c0">
      <origin xyz="0.0119 0.0003 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c4">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c5">
      <origin xyz="0 0.0047 0.0037" rpy="0 0 0"/>
      <geometry>
        <box size="0.0083 0.0026 0.0026"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c6">
      <origin xyz="-0.0048 0 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0012" length="0.0075"/>
      </geometry>
    </collision>
    <collision name="right_hand_s_c7">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_virtual_j">
    <inertial>
      <origin xyz="0.00036 0 -0.00145" rpy="0 0 0"/>
      <mass value="0.02377"/>
      <inertia ixx="1.443e-06" ixy="1.634e-09" ixz="1.101e-07" iyy="1.185e-06" iyz="-2.498e-09" izz="1.325e-06"/>
    </inertial>
    <visual name="right_hand_virtual_j_v0">
      <origin xyz="0.0004 -0.0001 -0.0015" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v1">
      <origin xyz="-0.0035 -0.0001 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0088 0.0182 0.0065"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v2">
      <origin xyz="0.0002 -0.0001 -0.0108" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0054" length="0.0037"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v3">
      <origin xyz="0.0088 -0.0001 -0.0048" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0116 0.0084"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v4">
      <origin xyz="0.0002 0.0104 -0.0006" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0009 0.0149"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v5">
      <origin xyz="0.0004 -0.0105 -0.0008" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_j_v6">
      <origin xyz="0.0058 -0.0001 -0.0094" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0116"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_virtual_j_c0">
      <origin xyz="0.0004 -0.0001 -0.0015" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.02"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c1">
      <origin xyz="-0.0035 -0.0001 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0088 0.0182 0.0065"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c2">
      <origin xyz="0.0002 -0.0001 -0.0108" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0054" length="0.0037"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c3">
      <origin xyz="0.0088 -0.0001 -0.0048" rpy="0 0 0"/>
      <geometry>
        <box size="0.0037 0.0116 0.0084"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c4">
      <origin xyz="0.0002 0.0104 -0.0006" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0009 0.0149"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c5">
      <origin xyz="0.0004 -0.0105 -0.0008" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_j_c6">
      <origin xyz="0.0058 -0.0001 -0.0094" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0116"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_j">
    <inertial>
      <origin xyz="0.02735 -0.00025 0.00005" rpy="0 0 0"/>
      <mass value="0.1377"/>
      <inertia ixx="5.206e-06" ixy="1.157e-06" ixz="-5.774e-08" iyy="4.144e-05" iyz="0" izz="4.312e-05"/>
    </inertial>
    <visual name="right_hand_j_v0">
      <origin xyz="0.033 -0.0007 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0441 0.0172 0.0128"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v1">
      <origin xyz="0.003 -0.0013 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.0096 0.0115"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v2">
      <origin xyz="0.0231 0.0086 -0.0003" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0019" length="0.0332"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v3">
      <origin xyz="-0.0056 0.0041 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0089 0.0115"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v4">
      <origin xyz="0.0563 -0.002 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0096 0.0032"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v5">
      <origin xyz="0.0011 0.0095 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0134 0.0019 0.0102"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_j_v6">
      <origin xyz="0.0563 -0.002 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0096 0.0032"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_j_c0">
      <origin xyz="0.033 -0.0007 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0441 0.0172 0.0128"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c1">
      <origin xyz="0.003 -0.0013 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.0096 0.0115"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c2">
      <origin xyz="0.0231 0.0086 -0.0003" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0019" length="0.0332"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c3">
      <origin xyz="-0.0056 0.0041 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0089 0.0115"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c4">
      <origin xyz="0.0563 -0.002 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0096 0.0032"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c5">
      <origin xyz="0.0011 0.0095 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0134 0.0019 0.0102"/>
      </geometry>
    </collision>
    <collision name="right_hand_j_c6">
      <origin xyz="0.0563 -0.002 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0026 0.0096 0.0032"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_n">
    <inertial>
      <origin xyz="0.01558 -0.00012 0.00005" rpy="0 0 0"/>
      <mass value="0.04207"/>
      <inertia ixx="1.79e-06" ixy="2.69e-08" ixz="-3.62e-08" iyy="6.698e-06" iyz="0" izz="6.256e-06"/>
    </inertial>
    <visual name="right_hand_n_v0">
      <origin xyz="0.0168 -0.0001 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0372 0.0126 0.0178"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_n_v1">
      <origin xyz="0.0152 0.007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0225 0.0016 0.012"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_n_v2">
      <origin xyz="0.0042 -0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0194 0.0094 0.0194"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_n_v3">
      <origin xyz="0.0176 -0.0072 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0272 0.0016 0.0115"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_n_v4">
      <origin xyz="0.0362 0.0002 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0016 0.0068 0.0162"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_n_c0">
      <origin xyz="0.0168 -0.0001 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0372 0.0126 0.0178"/>
      </geometry>
    </collision>
    <collision name="right_hand_n_c1">
      <origin xyz="0.0152 0.007 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0225 0.0016 0.012"/>
      </geometry>
    </collision>
    <collision name="right_hand_n_c2">
      <origin xyz="0.0042 -0.0001 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0194 0.0094 0.0194"/>
      </geometry>
    </collision>
    <collision name="right_hand_n_c3">
      <origin xyz="0.0176 -0.0072 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0272 0.0016 0.0115"/>
      </geometry>
    </collision>
    <collision name="right_hand_n_c4">
      <origin xyz="0.0362 0.0002 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0016 0.0068 0.0162"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_r">
    <inertial>
      <origin xyz="0.01083 0.0001 0.00001" rpy="0 0 0"/>
      <mass value="0.03229"/>
      <inertia ixx="9.133e-07" ixy="-2.648e-08" ixz="4.68e-09" iyy="1.641e-06" iyz="0" izz="1.661e-06"/>
    </inertial>
    <visual name="right_hand_r_v0">
      <origin xyz="0.0119 0.0002 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v2">
      <origin xyz="0.0022 -0.005 -0.0039" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v4">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0013" length="0.0079"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v5">
      <origin xyz="0.0002 0.0049 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v6">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_r_v7">
      <origin xyz="-0.0046 -0.0002 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <collision name="right_hand_r_c0">
      <origin xyz="0.0119 0.0002 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c2">
      <origin xyz="0.0022 -0.005 -0.0039" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c4">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0013" length="0.0079"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c5">
      <origin xyz="0.0002 0.0049 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c6">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_r_c7">
      <origin xyz="-0.0046 -0.0002 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_virtual_i">
    <inertial>
      <origin xyz="0.00031 -0.00003 -0.00144" rpy="0 0 0"/>
      <mass value="0.02377"/>
      <inertia ixx="1.45e-06" ixy="0" ixz="1.082e-07" iyy="1.161e-06" iyz="-4.336e-09" izz="1.314e-06"/>
    </inertial>
    <visual name="right_hand_virtual_i_v0">
      <origin xyz="0.0004 -0.0001 -0.0015" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0089" length="0.02"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v1">
      <origin xyz="-0.0035 0.0001 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0088 0.0186 0.0065"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v2">
      <origin xyz="0.0002 -0.0001 -0.0108" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0054" length="0.0037"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v3">
      <origin xyz="0.0085 0.0001 -0.0048" rpy="0 0 0"/>
      <geometry>
        <box size="0.0033 0.0121 0.0084"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v4">
      <origin xyz="0.0002 0.0104 -0.0006" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0009 0.0149"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v5">
      <origin xyz="-0.0001 -0.0106 -0.0008" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_virtual_i_v6">
      <origin xyz="0.0058 -0.0001 -0.0094" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0116"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_virtual_i_c0">
      <origin xyz="0.0004 -0.0001 -0.0015" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0089" length="0.02"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c1">
      <origin xyz="-0.0035 0.0001 0.0055" rpy="0 0 0"/>
      <geometry>
        <box size="0.0088 0.0186 0.0065"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c2">
      <origin xyz="0.0002 -0.0001 -0.0108" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0054" length="0.0037"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c3">
      <origin xyz="0.0085 0.0001 -0.0048" rpy="0 0 0"/>
      <geometry>
        <box size="0.0033 0.0121 0.0084"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c4">
      <origin xyz="0.0002 0.0104 -0.0006" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0009 0.0149"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c5">
      <origin xyz="-0.0001 -0.0106 -0.0008" rpy="0 0 0"/>
      <geometry>
        <box size="0.0065 0.0009 0.0144"/>
      </geometry>
    </collision>
    <collision name="right_hand_virtual_i_c6">
      <origin xyz="0.0058 -0.0001 -0.0094" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0015" length="0.0116"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_i">
    <inertial>
      <origin xyz="0.02401 0.00066 -0.00005" rpy="0 0 0"/>
      <mass value="0.12544"/>
      <inertia ixx="4.823e-06" ixy="4.097e-07" ixz="0" iyy="3.238e-05" iyz="0" izz="3.391e-05"/>
    </inertial>
    <visual name="right_hand_i_v0">
      <origin xyz="0.0279 0.0005 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0428 0.0177 0.0128"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_i_v1">
      <origin xyz="0.0006 -0.0011 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0116 0.0098 0.0116"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_i_v2">
      <origin xyz="0.0018 0.0093 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0153 0.0024 0.0098"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_i_v3">
      <origin xyz="-0.0058 0.0045 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0024 0.0086 0.011"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_i_v4">
      <origin xyz="0.0508 -0.0001 -0.0038" rpy="0 0 0"/>
      <geometry>
        <box size="0.0031 0.0092 0.0043"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_i_v5">
      <origin xyz="0.0508 -0.0001 0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0031 0.0092 0.0037"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_i_c0">
      <origin xyz="0.0279 0.0005 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0428 0.0177 0.0128"/>
      </geometry>
    </collision>
    <collision name="right_hand_i_c1">
      <origin xyz="0.0006 -0.0011 -0.0001" rpy="0 0 0"/>
      <geometry>
        <box size="0.0116 0.0098 0.0116"/>
      </geometry>
    </collision>
    <collision name="right_hand_i_c2">
      <origin xyz="0.0018 0.0093 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0153 0.0024 0.0098"/>
      </geometry>
    </collision>
    <collision name="right_hand_i_c3">
      <origin xyz="-0.0058 0.0045 0.0002" rpy="0 0 0"/>
      <geometry>
        <box size="0.0024 0.0086 0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_i_c4">
      <origin xyz="0.0508 -0.0001 -0.0038" rpy="0 0 0"/>
      <geometry>
        <box size="0.0031 0.0092 0.0043"/>
      </geometry>
    </collision>
    <collision name="right_hand_i_c5">
      <origin xyz="0.0508 -0.0001 0.0039" rpy="0 0 0"/>
      <geometry>
        <box size="0.0031 0.0092 0.0037"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_m">
    <inertial>
      <origin xyz="0.01064 -0.00065 -0.00001" rpy="0 0 0"/>
      <mass value="0.02488"/>
      <inertia ixx="1.017e-06" ixy="2.268e-08" ixz="0" iyy="2.691e-06" iyz="0" izz="2.296e-06"/>
    </inertial>
    <visual name="right_hand_m_v0">
      <origin xyz="0.0115 -0.0003 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0286 0.0118 0.0182"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_m_v1">
      <origin xyz="0.0013 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0136 0.0086 0.02"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_m_v2">
      <origin xyz="0.014 -0.0071 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0154 0.0018 0.0109"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_m_v3">
      <origin xyz="0.0265 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0014 0.0059 0.0163"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <visual name="right_hand_m_v4">
      <origin xyz="0.0095 -0.0066 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0136 0.0009 0.0145"/>
      </geometry>
      <material name="svh_link_black"/>
    </visual>
    <collision name="right_hand_m_c0">
      <origin xyz="0.0115 -0.0003 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0286 0.0118 0.0182"/>
      </geometry>
    </collision>
    <collision name="right_hand_m_c1">
      <origin xyz="0.0013 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0136 0.0086 0.02"/>
      </geometry>
    </collision>
    <collision name="right_hand_m_c2">
      <origin xyz="0.014 -0.0071 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0154 0.0018 0.0109"/>
      </geometry>
    </collision>
    <collision name="right_hand_m_c3">
      <origin xyz="0.0265 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0014 0.0059 0.0163"/>
      </geometry>
    </collision>
    <collision name="right_hand_m_c4">
      <origin xyz="0.0095 -0.0066 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.0136 0.0009 0.0145"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hand_q">
    <inertial>
      <origin xyz="0.01084 0.0001 -0.00001" rpy="0 0 0"/>
      <mass value="0.03234"/>
      <inertia ixx="9.155e-07" ixy="-2.654e-08" ixz="-4.153e-09" iyy="1.643e-06" iyz="0" izz="1.662e-06"/>
    </inertial>
    <visual name="right_hand_q_v0">
      <origin xyz="0.0119 0.0002 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v4">
      <origin xyz="-0.0046 -0.0002 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0013" length="0.0079"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v5">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v6">
      <origin xyz="0.0002 0.0049 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <visual name="right_hand_q_v7">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
      <material name="svh_tip_grey"/>
    </visual>
    <collision name="right_hand_q_c0">
      <origin xyz="0.0119 0.0002 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0075" length="0.0154"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c1">
      <origin xyz="0.0204 0 0" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0048" length="0.0018"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c2">
      <origin xyz="0.0022 -0.005 -0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c3">
      <origin xyz="0.0022 -0.005 0.004" rpy="0 1.570796 0"/>
      <geometry>
        <cylinder radius="0.0017" length="0.011"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c4">
      <origin xyz="-0.0046 -0.0002 0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0013" length="0.0079"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c5">
      <origin xyz="0.0002 0.0049 -0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c6">
      <origin xyz="0.0002 0.0049 0.0035" rpy="0 0 0"/>
      <geometry>
        <box size="0.0079 0.0031 0.0022"/>
      </geometry>
    </collision>
    <collision name="right_hand_q_c7">
      <origin xyz="-0.0046 -0.0002 -0.0037" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0014" length="0.0079"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_hand_Thumb_Flexion" type="revolute">
    <parent link="right_hand_virtual_a"/>
    <child link="right_hand_a"/>
    <origin xyz="0 0 0" rpy="0 0 -0.9704"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.9704" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_Thumb_Helper" type="fixed">
    <parent link="right_hand_z"/>
    <child link="right_hand_virtual_a"/>
    <origin xyz="0 0 0.04596" rpy="0 -1.5707 3.1416"/>
  </joint>
  <joint name="right_hand_Thumb_Opposition" type="revolute">
    <parent link="right_hand_e1"/>
    <child link="right_hand_z"/>
    <origin xyz="-0.0169 0.02626 0" rpy="0 0.2618 1.571"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.9879" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_f1" type="fixed">
    <parent link="right_hand_e1"/>
    <child link="right_hand_d"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f2" type="fixed">
    <parent link="right_hand_d"/>
    <child link="right_hand_h"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f3" type="fixed">
    <parent link="right_hand_h"/>
    <child link="right_hand_d2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f4" type="fixed">
    <parent link="right_hand_base_link"/>
    <child link="right_hand_e1"/>
    <origin xyz="0 -0.01313 0" rpy="0 0 0"/>
  </joint>
  <!-- fixed, as in schunk_svh_description 2.1.1 (upstream: 'temporarily due to defective DH algo'); the older FZI release made it a revolute mimic of right_hand_Thumb_Opposition (x1.0). -->
  <joint name="right_hand_j5" type="fixed">
    <parent link="right_hand_e1"/>
    <child link="right_hand_e2"/>
    <origin xyz="0.0184 0.006 0.0375" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f5" type="fixed">
    <parent link="right_hand_e2"/>
    <child link="right_hand_e3"/>
    <origin xyz="0 -0.0060 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f6" type="fixed">
    <parent link="right_hand_e3"/>
    <child link="right_hand_e"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f7" type="fixed">
    <parent link="right_hand_e"/>
    <child link="right_hand_e4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_f8" type="fixed">
    <parent link="right_hand_e"/>
    <child link="right_hand_e5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_hand_j3" type="revolute">
    <parent link="right_hand_a"/>
    <child link="right_hand_b"/>
    <origin xyz="0.0485 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.98506" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Thumb_Flexion" multiplier="1.01511" offset="0"/>
  </joint>
  <joint name="right_hand_j4" type="revolute">
    <parent link="right_hand_b"/>
    <child link="right_hand_c"/>
    <origin xyz="0.030 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.406" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Thumb_Flexion" multiplier="1.44889" offset="0"/>
  </joint>
  <joint name="right_hand_Index_Finger_Distal" type="revolute">
    <parent link="right_hand_l"/>
    <child link="right_hand_p"/>
    <origin xyz="0.04804 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.334" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_Index_Finger_Proximal" type="revolute">
    <parent link="right_hand_virtual_l"/>
    <child link="right_hand_l"/>
    <origin xyz="0 0 0" rpy="-1.5707 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.79849" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_j14" type="revolute">
    <parent link="right_hand_p"/>
    <child link="right_hand_t"/>
    <origin xyz="0.026 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.394" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Index_Finger_Distal" multiplier="1.0450" offset="0"/>
  </joint>
  <joint name="right_hand_Middle_Finger_Proximal" type="revolute">
    <parent link="right_hand_virtual_k"/>
    <child link="right_hand_k"/>
    <origin xyz="0 0 0" rpy="-1.5707 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.79849" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_Middle_Finger_Distal" type="revolute">
    <parent link="right_hand_k"/>
    <child link="right_hand_o"/>
    <origin xyz="0.05004 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.334" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_j15" type="revolute">
    <parent link="right_hand_o"/>
    <child link="right_hand_s"/>
    <origin xyz="0.032 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.334" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Middle_Finger_Distal" multiplier="1.0454" offset="0"/>
  </joint>
  <joint name="right_hand_Ring_Finger" type="revolute">
    <parent link="right_hand_virtual_j"/>
    <child link="right_hand_j"/>
    <origin xyz="0 0 0" rpy="1.5707 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.98175" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_j12" type="revolute">
    <parent link="right_hand_j"/>
    <child link="right_hand_n"/>
    <origin xyz="0.05004 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.334" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Ring_Finger" multiplier="1.3588" offset="0"/>
  </joint>
  <joint name="right_hand_j16" type="revolute">
    <parent link="right_hand_n"/>
    <child link="right_hand_r"/>
    <origin xyz="0.032 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.395" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Ring_Finger" multiplier="1.42093" offset="0"/>
  </joint>
  <joint name="right_hand_Pinky" type="revolute">
    <parent link="right_hand_virtual_i"/>
    <child link="right_hand_i"/>
    <origin xyz="0 0 0" rpy="1.5707 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.98175" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="right_hand_j13" type="revolute">
    <parent link="right_hand_i"/>
    <child link="right_hand_m"/>
    <origin xyz="0.04454 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.334" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Pinky" multiplier="1.35880" offset="0"/>
  </joint>
  <joint name="right_hand_j17" type="revolute">
    <parent link="right_hand_m"/>
    <child link="right_hand_q"/>
    <origin xyz="0.022 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.3971" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Pinky" multiplier="1.42307" offset="0"/>
  </joint>
  <joint name="right_hand_index_spread" type="revolute">
    <parent link="right_hand_d2"/>
    <child link="right_hand_virtual_l"/>
    <origin xyz="-0.025 0 0.110" rpy="0 -1.5707 1.5707"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.28833" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Finger_Spread" multiplier="0.5" offset="0"/>
  </joint>
  <joint name="right_hand_middle_spread_dummy" type="fixed">
    <parent link="right_hand_d"/>
    <child link="right_hand_virtual_k"/>
    <origin xyz="0 0 0.110" rpy="0 -1.5707 1.5707"/>
  </joint>
  <joint name="right_hand_ring_spread" type="revolute">
    <parent link="right_hand_e5"/>
    <child link="right_hand_virtual_j"/>
    <origin xyz="0.003855 0 0.0655" rpy="-1.5707 -1.5707 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.28833" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
    <mimic joint="right_hand_Finger_Spread" multiplier="0.5" offset="0"/>
  </joint>
  <joint name="right_hand_Finger_Spread" type="revolute">
    <parent link="right_hand_e4"/>
    <child link="right_hand_virtual_i"/>
    <origin xyz="0.025355 0 0.056" rpy="-1.5707 -1.5707 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.5829" effort="1000.0" velocity="1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
</robot>
