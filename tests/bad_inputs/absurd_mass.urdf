<!-- expect: mass is absurdly large -->
<robot name="r">
  <link name="a"><inertial><mass value="1e12"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
</robot>
