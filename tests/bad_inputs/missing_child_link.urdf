<?xml version="1.0"?>
<robot name="bad">
  <link name="world"/>
  <joint name="joint1" type="revolute">
    <parent link="world"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
