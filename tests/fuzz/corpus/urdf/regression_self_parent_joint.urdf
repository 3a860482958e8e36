<?xml version="1.0"?>
<!-- Regression (fuzz_urdf, a timeout): a joint whose parent link is its own child. urdfdom
     accepts the cycle; walking from the tip to the base looped for ever, growing memory. -->
<robot name="cycle">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="tool0"/><child link="tool0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
