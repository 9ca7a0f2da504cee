<?xml version="1.0"?>
<!--
  Barrett BH8-282 three-finger hand, written by and for warpgrasp.
  Kinematics (link tree, link/joint names, joint origins, axes, limits, mimic couplings, effort,
  velocity, damping, friction and link masses) are the numbers of the public bh282.urdf.xacro of
  https://github.com/RobotnikAutomation/barrett_hand_common (commit b3d96febf8ef7b2aae4dab6015928918324c364a).
  All geometry (visual and collision) is warpgrasp's own: URDF box and cylinder primitives fitted to the
  real link shapes; inertias are computed from that geometry.  Geometry: Apache-2.0 (warpgrasp).
  See README.md in this folder.
-->
<robot name="barrett_bh8_282">
  <material name="bh_palm_silver">
    <color rgba="0.78 0.78 0.80 1"/>
  </material>
  <material name="bh_knuckle_black">
    <color rgba="0.18 0.18 0.19 1"/>
  </material>
  <material name="bh_finger_black">
    <color rgba="0.10 0.10 0.11 1"/>
  </material>
  <link name="bh_base_link">
    <inertial>
      <origin xyz="0 0.00014 0.02495" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.002286" ixy="0" ixz="0" iyy="0.002264" iyz="0" izz="0.00251"/>
    </inertial>
    <visual name="bh_base_link_v0">
      <origin xyz="0 0.0001 0.0126" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.044" length="0.0252"/>
      </geometry>
      <material name="bh_palm_silver"/>
    </visual>
    <visual name="bh_base_link_v1">
      <origin xyz="0 0.0001 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0252 0.0689 0.0303"/>
      </geometry>
      <material name="bh_palm_silver"/>
    </visual>
    <visual name="bh_base_link_v2">
      <origin xyz="-0.0184 0.0001 0.0555" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0264" length="0.0101"/>
      </geometry>
      <material name="bh_palm_silver"/>
    </visual>
    <visual name="bh_base_link_v3">
      <origin xyz="0.0185 0.0001 0.0555" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0264" length="0.0101"/>
      </geometry>
      <material name="bh_palm_silver"/>
    </visual>
    <collision name="bh_base_link_c0">
      <origin xyz="0 0.0001 0.0126" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.044" length="0.0252"/>
      </geometry>
    </collision>
    <collision name="bh_base_link_c1">
      <origin xyz="0 0.0001 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0252 0.0689 0.0303"/>
      </geometry>
    </collision>
    <collision name="bh_base_link_c2">
      <origin xyz="-0.0184 0.0001 0.0555" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0264" length="0.0101"/>
      </geometry>
    </collision>
    <collision name="bh_base_link_c3">
      <origin xyz="0.0185 0.0001 0.0555" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0264" length="0.0101"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_31_link">
    <inertial>
      <origin xyz="-0.04815 -0.00011 0.02083" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.76e-05" ixy="0" ixz="5.397e-07" iyy="1.813e-05" iyz="0" izz="1.032e-05"/>
    </inertial>
    <visual name="bh_finger_31_link_v0">
      <origin xyz="-0.0484 -0.0001 0.0206" rpy="0 0 0"/>
      <geometry>
        <box size="0.0258 0.0239 0.0348"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_31_link_v1">
      <origin xyz="-0.0484 0.0073 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0155 0.009 0.0045"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_31_link_v2">
      <origin xyz="-0.0484 -0.0075 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0155 0.009 0.0045"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_31_link_v3">
      <origin xyz="-0.0419 -0.0001 0.0016" rpy="0 0 0"/>
      <geometry>
        <box size="0.0129 0.0239 0.0032"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <collision name="bh_finger_31_link_c0">
      <origin xyz="-0.0484 -0.0001 0.0206" rpy="0 0 0"/>
      <geometry>
        <box size="0.0258 0.0239 0.0348"/>
      </geometry>
    </collision>
    <collision name="bh_finger_31_link_c1">
      <origin xyz="-0.0484 0.0073 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0155 0.009 0.0045"/>
      </geometry>
    </collision>
    <collision name="bh_finger_31_link_c2">
      <origin xyz="-0.0484 -0.0075 0.0403" rpy="0 0 0"/>
      <geometry>
        <box size="0.0155 0.009 0.0045"/>
      </geometry>
    </collision>
    <collision name="bh_finger_31_link_c3">
      <origin xyz="-0.0419 -0.0001 0.0016" rpy="0 0 0"/>
      <geometry>
        <box size="0.0129 0.0239 0.0032"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_32_link">
    <inertial>
      <origin xyz="-0.03109 0.00186 0.0007" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="6.965e-06" ixy="2.59e-06" ixz="1.073e-07" iyy="5.64e-05" iyz="0" izz="5.771e-05"/>
    </inertial>
    <visual name="bh_finger_32_link_v0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_32_link_v6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_32_link_c0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
    </collision>
    <collision name="bh_finger_32_link_c6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_33_link">
    <inertial>
      <origin xyz="-0.01857 0.01789 0.0004" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.993e-05" ixy="1.365e-05" ixz="5.536e-08" iyy="2.105e-05" iyz="-1.009e-07" izz="3.172e-05"/>
    </inertial>
    <visual name="bh_finger_33_link_v0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_33_link_v7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_33_link_c0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
    </collision>
    <collision name="bh_finger_33_link_c7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_11_link">
    <inertial>
      <origin xyz="-0.0301 -0.00018 0.01693" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.885e-05" ixy="-1.436e-07" ixz="8.03e-06" iyy="6.274e-05" iyz="0" izz="5.429e-05"/>
    </inertial>
    <visual name="bh_finger_11_link_v0">
      <origin xyz="-0.0272 -0.0002 0.0126" rpy="0 0 0"/>
      <geometry>
        <box size="0.0756 0.0242 0.0252"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v1">
      <origin xyz="-0.0499 0.0074 0.0348" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0141" length="0.0091"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v2">
      <origin xyz="-0.0499 -0.0083 0.0358" rpy="0 0 0"/>
      <geometry>
        <box size="0.0302 0.0081 0.0212"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v3">
      <origin xyz="0 0.0003 -0.0025" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v4">
      <origin xyz="0 0.0003 0.0278" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v5">
      <origin xyz="-0.0322 -0.0002 0.0258" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0042" length="0.0242"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_11_link_v6">
      <origin xyz="-0.0358 0.0074 0.0308" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0053" length="0.0091"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <collision name="bh_finger_11_link_c0">
      <origin xyz="-0.0272 -0.0002 0.0126" rpy="0 0 0"/>
      <geometry>
        <box size="0.0756 0.0242 0.0252"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c1">
      <origin xyz="-0.0499 0.0074 0.0348" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0141" length="0.0091"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c2">
      <origin xyz="-0.0499 -0.0083 0.0358" rpy="0 0 0"/>
      <geometry>
        <box size="0.0302 0.0081 0.0212"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c3">
      <origin xyz="0 0.0003 -0.0025" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c4">
      <origin xyz="0 0.0003 0.0278" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c5">
      <origin xyz="-0.0322 -0.0002 0.0258" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0042" length="0.0242"/>
      </geometry>
    </collision>
    <collision name="bh_finger_11_link_c6">
      <origin xyz="-0.0358 0.0074 0.0308" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0053" length="0.0091"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_12_link">
    <inertial>
      <origin xyz="-0.03109 0.00186 0.0007" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="6.965e-06" ixy="2.59e-06" ixz="1.073e-07" iyy="5.64e-05" iyz="0" izz="5.771e-05"/>
    </inertial>
    <visual name="bh_finger_12_link_v0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_12_link_v6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_12_link_c0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
    </collision>
    <collision name="bh_finger_12_link_c6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_13_link">
    <inertial>
      <origin xyz="-0.01857 0.01789 0.0004" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.993e-05" ixy="1.365e-05" ixz="5.536e-08" iyy="2.105e-05" iyz="-1.009e-07" izz="3.172e-05"/>
    </inertial>
    <visual name="bh_finger_13_link_v0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_13_link_v7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_13_link_c0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
    </collision>
    <collision name="bh_finger_13_link_c7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_21_link">
    <inertial>
      <origin xyz="-0.0301 -0.00018 0.01693" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.885e-05" ixy="-1.436e-07" ixz="8.03e-06" iyy="6.274e-05" iyz="0" izz="5.429e-05"/>
    </inertial>
    <visual name="bh_finger_21_link_v0">
      <origin xyz="-0.0272 -0.0002 0.0126" rpy="0 0 0"/>
      <geometry>
        <box size="0.0756 0.0242 0.0252"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v1">
      <origin xyz="-0.0499 0.0074 0.0348" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0141" length="0.0091"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v2">
      <origin xyz="-0.0499 -0.0083 0.0358" rpy="0 0 0"/>
      <geometry>
        <box size="0.0302 0.0081 0.0212"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v3">
      <origin xyz="0 0.0003 -0.0025" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v4">
      <origin xyz="0 0.0003 0.0278" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v5">
      <origin xyz="-0.0322 -0.0002 0.0258" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0042" length="0.0242"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <visual name="bh_finger_21_link_v6">
      <origin xyz="-0.0358 0.0074 0.0308" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0053" length="0.0091"/>
      </geometry>
      <material name="bh_knuckle_black"/>
    </visual>
    <collision name="bh_finger_21_link_c0">
      <origin xyz="-0.0272 -0.0002 0.0126" rpy="0 0 0"/>
      <geometry>
        <box size="0.0756 0.0242 0.0252"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c1">
      <origin xyz="-0.0499 0.0074 0.0348" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0141" length="0.0091"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c2">
      <origin xyz="-0.0499 -0.0083 0.0358" rpy="0 0 0"/>
      <geometry>
        <box size="0.0302 0.0081 0.0212"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c3">
      <origin xyz="0 0.0003 -0.0025" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c4">
      <origin xyz="0 0.0003 0.0278" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0088" length="0.005"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c5">
      <origin xyz="-0.0322 -0.0002 0.0258" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0042" length="0.0242"/>
      </geometry>
    </collision>
    <collision name="bh_finger_21_link_c6">
      <origin xyz="-0.0358 0.0074 0.0308" rpy="-1.570796 0 0"/>
      <geometry>
        <cylinder radius="0.0053" length="0.0091"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_22_link">
    <inertial>
      <origin xyz="-0.03109 0.00186 0.0007" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="6.965e-06" ixy="2.59e-06" ixz="1.073e-07" iyy="5.64e-05" iyz="0" izz="5.771e-05"/>
    </inertial>
    <visual name="bh_finger_22_link_v0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_22_link_v6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_22_link_c0">
      <origin xyz="-0.0372 0.0025 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.043 0.0231 0.0191"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c1">
      <origin xyz="-0.0002 -0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.01" length="0.0207"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c2">
      <origin xyz="-0.0683 0.0029 0.0015" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0191 0.0191 0.008"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c3">
      <origin xyz="-0.0042 0.0001 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.0231 0.0247 0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c4">
      <origin xyz="-0.0699 0.003 -0.0057" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.0049" length="0.0064"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c5">
      <origin xyz="-0.0699 0.003 0.007" rpy="0 0 -0.050615"/>
      <geometry>
        <cylinder radius="0.005" length="0.0032"/>
      </geometry>
    </collision>
    <collision name="bh_finger_22_link_c6">
      <origin xyz="0.0093 -0.0006 0.0007" rpy="0 0 -0.050615"/>
      <geometry>
        <box size="0.004 0.0167 0.0064"/>
      </geometry>
    </collision>
  </link>
  <link name="bh_finger_23_link">
    <inertial>
      <origin xyz="-0.01857 0.01789 0.0004" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.993e-05" ixy="1.365e-05" ixz="5.536e-08" iyy="2.105e-05" iyz="-1.009e-07" izz="3.172e-05"/>
    </inertial>
    <visual name="bh_finger_23_link_v0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <visual name="bh_finger_23_link_v7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
      <material name="bh_finger_black"/>
    </visual>
    <collision name="bh_finger_23_link_c0">
      <origin xyz="-0.0229 0.0216 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0434 0.0147 0.0227"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c1">
      <origin xyz="-0.0009 0.0006 0.0088" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0098" length="0.006"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c2">
      <origin xyz="-0.0012 0.0098 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0281 0.0047 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c3">
      <origin xyz="-0.0082 -0.0011 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.02 0.006 0.0073"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c4">
      <origin xyz="-0.0012 0.0013 -0.0092" rpy="0 0 -0.785398"/>
      <geometry>
        <cylinder radius="0.0085" length="0.0033"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c5">
      <origin xyz="-0.0413 0.0362 0.0005" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0033 0.0107 0.0187"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c6">
      <origin xyz="-0.0116 0.0221 0.0011" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0267 0.002 0.0174"/>
      </geometry>
    </collision>
    <collision name="bh_finger_23_link_c7">
      <origin xyz="0.0043 -0.0051 -0.0059" rpy="0 0 -0.785398"/>
      <geometry>
        <box size="0.0047 0.0114 0.0073"/>
      </geometry>
    </collision>
  </link>
  <joint name="bh_j31_joint" type="fixed">
    <parent link="bh_base_link"/>
    <child link="bh_finger_31_link"/>
    <origin xyz="0 0 0.0252" rpy="0 0 -1.570796327"/>
  </joint>
  <joint name="bh_j32_joint" type="revolute">
    <parent link="bh_finger_31_link"/>
    <child link="bh_finger_32_link"/>
    <origin xyz="-0.05 0 0.0339" rpy="1.5708 -8.8281E-17 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
  </joint>
  <joint name="bh_j33_joint" type="revolute">
    <parent link="bh_finger_32_link"/>
    <child link="bh_finger_33_link"/>
    <origin xyz="-0.069936 0.003 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
    <mimic joint="bh_j32_joint" multiplier="0.3442622950819672" offset="0"/>
  </joint>
  <joint name="bh_j11_joint" type="revolute">
    <parent link="bh_base_link"/>
    <child link="bh_finger_11_link"/>
    <origin xyz="-0.025 0 0.0252" rpy="0 0 1.5708"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="3.1416" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
  </joint>
  <joint name="bh_j12_joint" type="revolute">
    <parent link="bh_finger_11_link"/>
    <child link="bh_finger_12_link"/>
    <origin xyz="-0.05 0 0.0339" rpy="1.5708 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
  </joint>
  <joint name="bh_j13_joint" type="revolute">
    <parent link="bh_finger_12_link"/>
    <child link="bh_finger_13_link"/>
    <origin xyz="-0.069936 0.003 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
    <mimic joint="bh_j12_joint" multiplier="0.3442622950819672" offset="0"/>
  </joint>
  <joint name="bh_j21_joint" type="revolute">
    <parent link="bh_base_link"/>
    <child link="bh_finger_21_link"/>
    <origin xyz="0.025 0 0.0252" rpy="0 0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.1416" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
    <mimic joint="bh_j11_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="bh_j22_joint" type="revolute">
    <parent link="bh_finger_21_link"/>
    <child link="bh_finger_22_link"/>
    <origin xyz="-0.05 0 0.0339" rpy="1.5708 -8.8281E-17 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
  </joint>
  <joint name="bh_j23_joint" type="revolute">
    <parent link="bh_finger_22_link"/>
    <child link="bh_finger_23_link"/>
    <origin xyz="-0.069936 0.003 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="30.0" velocity="2.0"/>
    <dynamics damping="100.0" friction="1.0"/>
    <mimic joint="bh_j22_joint" multiplier="0.3442622950819672" offset="0"/>
  </joint>
</robot>
