<?xml version="1.0"?>
<!-- A parallel gripper written the way third-party robot descriptions are: package:// mesh URIs,
     meshes in millimetres with a scale, a mimic joint, visual and collision elements. -->
<robot name="acme_gripper">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="8.3e-05" ixy="0" ixz="0" iyy="2.83e-04" iyz="0" izz="3.33e-04"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://acme_gripper/meshes/palm.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://acme_gripper/meshes/palm.stl" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.1e-05" ixy="0" ixz="0" iyy="3.1e-05" iyz="0" izz="1.7e-06"/>
    </inertial>
    <collision>
      <geometry><mesh filename="package://acme_gripper/meshes/finger.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.1e-05" ixy="0" ixz="0" iyy="3.1e-05" iyz="0" izz="1.7e-06"/>
    </inertial>
    <collision>
      <geometry><mesh filename="package://acme_gripper/meshes/finger.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="7.5e-06" ixy="0" ixz="0" iyy="7.5e-06" iyz="0" izz="7.5e-06"/>
    </inertial>
    <collision>
      <geometry><mesh filename="package://acme_gripper/meshes/sensor.dae"/></geometry>
    </collision>
  </link>
  <link name="tool_frame"/>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="0 0.03 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="0.02" effort="20" velocity="0.1"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0 -0.03 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="0.02" effort="20" velocity="0.1"/>
    <mimic joint="left_finger_joint" multiplier="-1" offset="0.001"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="palm"/>
    <child link="sensor"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="palm"/>
    <child link="tool_frame"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
