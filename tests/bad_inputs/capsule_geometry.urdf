<!-- expect: unsupported geometry <capsule> -->
<robot name="r">
  <link name="a"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><capsule radius="0.1" length="0.2"/></geometry></collision></link>
</robot>
