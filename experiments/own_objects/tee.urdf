<?xml version="1.0"?>
<!-- A T-shaped handle, two links welded by a fixed joint, modelled along y (its long axis):
     no <grasplab> block, so it rests as its geometry does and is grasped along its long axis. -->
<robot name="tee">
  <link name="shaft">
    <inertial>
      <mass value="0.15"/>
      <inertia ixx="2.8e-4" ixy="0" ixz="0" iyy="7.5e-6" iyz="0" izz="2.8e-4"/>
    </inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.01" length="0.15"/></geometry></collision>
  </link>
  <link name="bar">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="1.6e-6" ixy="0" ixz="0" iyy="2.75e-5" iyz="0" izz="2.75e-5"/>
    </inertial>
    <collision><origin rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.008" length="0.08"/></geometry></collision>
  </link>
  <joint name="weld" type="fixed"><parent link="shaft"/><child link="bar"/><origin xyz="0 0.075 0"/></joint>
</robot>
