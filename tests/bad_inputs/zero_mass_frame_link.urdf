<?xml version="1.0"?>
<!-- A massless frame link whose zero mass comes with a non-zero inertia: rejected. -->
<robot name="bad">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool0"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="a"/><child link="tool0"/><origin xyz="0 0 0.1"/></joint>
</robot>
