<?xml version="1.0"?>
<!-- A door wedge from a binary STL (meshes/wedge.stl: a triangular prism 8 cm long, 4 cm wide,
     3 cm high, its frame at a corner of the base); no <grasplab> block. -->
<robot name="wedge">
  <link name="wedge">
    <inertial>
      <origin xyz="0.04 0.02 0.01"/>
      <mass value="0.1"/>
      <inertia ixx="1.9e-5" ixy="0" ixz="0" iyy="5.9e-5" iyz="0" izz="6.2e-5"/>
    </inertial>
    <visual><geometry><mesh filename="meshes/wedge.stl"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/wedge.stl"/></geometry></collision>
  </link>
</robot>
