<?xml version="1.0"?>
<!-- Found by fuzz_urdf: a prismatic joint off the chain whose <limit> has no lower/upper is
     unlimited, so a lock value of 1e307 m was accepted and the welded finger's centre of mass
     and inertia became infinite and NaN. -->
<robot name="lock_huge">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="finger"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="a"/><child link="finger"/><axis xyz="0 1 0"/><limit velocity="1" effort="10"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="a"/><child link="tcp"/><origin xyz="0 0 0.1"/></joint>
</robot>
