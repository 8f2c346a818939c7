<?xml version="1.0"?>
<!-- A 5 cm ball (a squash ball's size), 60 g; no <grasplab> block. -->
<robot name="ball">
  <link name="ball">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
    <collision><geometry><sphere radius="0.025"/></geometry></collision>
  </link>
</robot>
