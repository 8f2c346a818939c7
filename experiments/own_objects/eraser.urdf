<?xml version="1.0"?>
<!-- A plain object URDF, as a dataset or a user would write it: no <grasplab> block, so GraspLab
     computes its resting poses from its collision geometry (grasplab inspect lists them). -->
<robot name="eraser">
  <link name="eraser">
    <inertial>
      <mass value="0.08"/>
      <inertia ixx="5.67e-6" ixy="0" ixz="0" iyy="2.55e-5" iyz="0" izz="2.82e-5"/>
    </inertial>
    <visual><geometry><box size="0.06 0.025 0.015"/></geometry></visual>
    <collision><geometry><box size="0.06 0.025 0.015"/></geometry></collision>
  </link>
</robot>
