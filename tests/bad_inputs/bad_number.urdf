<!-- expect: must be 3 numbers -->
<robot name="r">
  <link name="a"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><origin xyz="0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
</robot>
