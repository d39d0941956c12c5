<?xml version="1.0"?>
<!-- Found by fuzz_urdf: a mesh filename with a newline in it (legal XML) was echoed as it was,
     so the error spanned three lines. -->
<robot name="newline_mesh">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><mesh filename="meshes/a
b.stl"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
