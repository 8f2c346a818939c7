<?xml version="1.0"?>
<!-- A table with a visual and no collision geometry: nothing to stand objects on. -->
<robot name="ghost_table">
  <link name="top">
    <inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="1.2 0.8 0.04"/></geometry></visual>
  </link>
</robot>
