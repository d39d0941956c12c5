<?xml version="1.0"?>
<!-- minimised from a fuzz_urdf failure: quick-xml's message quoted the raw text across lines -->
<robot name="bad">
  <link name="world"/>
  <link name="link1">
    <visual><geometry><box size="1 1 1"/></link1
    "/>
  </link>
</robot>
