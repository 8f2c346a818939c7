<?xml version="1.0"?>
<!-- A massless root link with geometry: no free body can be built from it. -->
<robot name="massless_root">
  <link name="base_link">
    <collision><geometry><box size="0.1 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="hinge" type="revolute"><parent link="base_link"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm">
    <inertial><mass value="0.05"/><inertia ixx="1e-6" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.1 0.02 0.02"/></geometry></collision>
  </link>
</robot>
