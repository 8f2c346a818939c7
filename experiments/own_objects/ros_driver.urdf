<?xml version="1.0"?>
<!-- A screwdriver as a ROS description would write it: a massless base_link frame (here at the
     shaft's tip), the handle welded to it, the shaft welded to the handle; no <grasplab> block.
     GraspLab makes the root the handle (the base_link's name kept as the root, the handle's as
     a frame) and keeps the shaft a welded link. Modelled along x; SI units. -->
<robot name="ros_driver">
  <link name="base_link"/>
  <joint name="base_to_handle" type="fixed">
    <parent link="base_link"/><child link="handle"/>
    <origin xyz="0.13 0 0"/>
  </joint>
  <link name="handle">
    <inertial>
      <mass value="0.08"/>
      <inertia ixx="9.0e-6" ixy="0" ixz="0" iyy="7.1e-5" iyz="0" izz="7.1e-5"/>
    </inertial>
    <collision><origin rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.015" length="0.10"/></geometry></collision>
  </link>
  <joint name="handle_to_shaft" type="fixed">
    <parent link="handle"/><child link="shaft"/>
    <origin xyz="-0.09 0 0"/>
  </joint>
  <link name="shaft">
    <inertial>
      <mass value="0.02"/>
      <inertia ixx="9.0e-8" ixy="0" ixz="0" iyy="1.07e-5" iyz="0" izz="1.07e-5"/>
    </inertial>
    <collision><origin rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.003" length="0.08"/></geometry></collision>
  </link>
</robot>
