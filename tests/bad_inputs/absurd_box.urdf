<!-- expect: absurdly large -->
<robot name="r">
  <link name="a"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><box size="1e30 1e30 1e30"/></geometry></collision></link>
</robot>
