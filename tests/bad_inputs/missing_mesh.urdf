<?xml version="1.0"?>
<!-- A collision mesh that no directory of the package search path holds. -->
<robot name="bad">
  <link name="world"/>
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><mesh filename="package://no_such_package/meshes/a.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
