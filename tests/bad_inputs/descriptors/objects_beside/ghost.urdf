<?xml version="1.0"?>
<!-- An object with a visual but no collision geometry: nothing to rest on the table. -->
<robot name="ghost">
  <link name="ghost">
    <inertial><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="4e-5" iyz="0" izz="4e-5"/></inertial>
    <visual><geometry><box size="0.1 0.015 0.004"/></geometry></visual>
  </link>
</robot>
