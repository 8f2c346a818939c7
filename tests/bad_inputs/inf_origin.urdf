<!-- expect: link 'a' <collision> <origin> -->
<robot name="r">
  <link name="a"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><origin xyz="0 0 0" rpy="inf 0 0"/><geometry><box size="1 1 1"/></geometry></collision></link>
</robot>
