<?xml version="1.0"?>
<!-- A table as ROS packages describe one: a frame on the floor, a top and four legs, no GraspLab extensions. -->
<robot name="ros_table">
  <link name="base_link"/>
  <joint name="top_joint" type="fixed"><parent link="base_link"/><child link="top"/><origin xyz="0.1 0 0.70"/></joint>
  <link name="top">
    <inertial><mass value="15"/><inertia ixx="0.8" iyy="1.8" izz="2.6" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="1.2 0.8 0.04"/></geometry></visual>
    <collision><geometry><box size="1.2 0.8 0.04"/></geometry></collision>
  </link>
  <joint name="leg1_joint" type="fixed"><parent link="base_link"/><child link="leg1"/><origin xyz="0.55 0.35 0.34"/></joint>
  <link name="leg1">
    <inertial><mass value="1"/><inertia ixx="0.04" iyy="0.04" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><cylinder radius="0.025" length="0.68"/></geometry></collision>
  </link>
  <joint name="leg2_joint" type="fixed"><parent link="base_link"/><child link="leg2"/><origin xyz="-0.55 0.35 0.34"/></joint>
  <link name="leg2">
    <inertial><mass value="1"/><inertia ixx="0.04" iyy="0.04" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><cylinder radius="0.025" length="0.68"/></geometry></collision>
  </link>
  <joint name="leg3_joint" type="fixed"><parent link="base_link"/><child link="leg3"/><origin xyz="0.55 -0.35 0.34"/></joint>
  <link name="leg3">
    <inertial><mass value="1"/><inertia ixx="0.04" iyy="0.04" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><cylinder radius="0.025" length="0.68"/></geometry></collision>
  </link>
  <joint name="leg4_joint" type="fixed"><parent link="base_link"/><child link="leg4"/><origin xyz="-0.55 -0.35 0.34"/></joint>
  <link name="leg4">
    <inertial><mass value="1"/><inertia ixx="0.04" iyy="0.04" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><cylinder radius="0.025" length="0.68"/></geometry></collision>
  </link>
</robot>
