<!-- expect: scale' is absurdly large -->
<robot name="r">
  <link name="a"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><mesh filename="flat_mesh.obj" scale="1e9 1e9 1e9"/></geometry></collision></link>
</robot>
