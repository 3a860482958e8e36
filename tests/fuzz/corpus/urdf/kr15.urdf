<?xml version="1.0"?>
<!--
  KUKA KR 15/2 for trajswarm.
  Kinematics: the standard Denavit-Hartenberg table of shared/notes/kr15.md, joint i rotating about
  the z axis of DH frame i-1 (joint angle = DH theta, base_link = DH frame 0, tool0 = DH frame 6):
  joint_i's origin is TransZ(d_{i-1}) TransX(a_{i-1}) RotX(alpha_{i-1}), i.e. xyz="a 0 d" rpy="alpha 0 0".
  Limits: placeholders from the KR 16-2 (ROS-Industrial description) mapped to this table
  (theta1 = -A1, theta2 = A2, theta3 = A3 - 90 deg); velocities 156,156,156,330,330,615 deg/s.
  Acceleration limits are not part of URDF: see kr15_limits.yaml beside this file.
  Collision: spheres sized from a public sphere model of the KR15 (radii in metres), placed along
  each link; sizes, not exact geometry.
  Inertials: DERIVED, not measured: each link is its collision spheres filled with one density so
  that the whole arm weighs an assumed 235 kg (derive_inertials.py beside this file prints them;
  see docs/robot.md). Replace them with the manufacturer's or identified values when known.
-->
<robot name="kuka_kr15">
  <link name="base_link">
    <collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><sphere radius="0.372"/></geometry></collision>
    <inertial><origin xyz="0.0000 0.0000 0.2000" rpy="0 0 0"/><mass value="74.782"/><inertia ixx="4.1395" ixy="0.0000" ixz="0.0000" iyy="4.1395" iyz="0.0000" izz="4.1395"/></inertial>
  </link>
  <link name="link_1">
    <collision><origin xyz="0 0 0.42" rpy="0 0 0"/><geometry><sphere radius="0.284"/></geometry></collision>
    <collision><origin xyz="0.3 0 0.675" rpy="0 0 0"/><geometry><sphere radius="0.297"/></geometry></collision>
    <inertial><origin xyz="0.1601 0.0000 0.5560" rpy="0 0 0"/><mass value="71.333"/><inertia ixx="3.5707" ixy="0.0000" ixz="-1.3581" iyy="5.1685" iyz="0.0000" izz="4.0141"/></inertial>
  </link>
  <link name="link_2">
    <collision><origin xyz="0.2 0 0" rpy="0 0 0"/><geometry><sphere radius="0.211"/></geometry></collision>
    <collision><origin xyz="0.48 0 0" rpy="0 0 0"/><geometry><sphere radius="0.190"/></geometry></collision>
    <inertial><origin xyz="0.3182 0.0000 0.0000" rpy="0 0 0"/><mass value="23.610"/><inertia ixx="0.3869" ixy="0.0000" ixz="0.0000" iyy="0.8384" iyz="0.0000" izz="0.8384"/></inertial>
  </link>
  <link name="link_3">
    <collision><origin xyz="0.1 0 0" rpy="0 0 0"/><geometry><sphere radius="0.329"/></geometry></collision>
    <inertial><origin xyz="0.1000 0.0000 0.0000" rpy="0 0 0"/><mass value="51.732"/><inertia ixx="2.2398" ixy="0.0000" ixz="0.0000" iyy="2.2398" iyz="0.0000" izz="2.2398"/></inertial>
  </link>
  <link name="link_4">
    <collision><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><sphere radius="0.157"/></geometry></collision>
    <collision><origin xyz="0 0 0.45" rpy="0 0 0"/><geometry><sphere radius="0.154"/></geometry></collision>
    <inertial><origin xyz="0.0000 0.0000 0.3471" rpy="0 0 0"/><mass value="10.927"/><inertia ixx="0.2149" ixy="0.0000" ixz="0.0000" iyy="0.2149" iyz="0.0000" izz="0.1058"/></inertial>
  </link>
  <link name="link_5">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.089"/></geometry></collision>
    <inertial><origin xyz="0.0000 0.0000 0.0000" rpy="0 0 0"/><mass value="1.024"/><inertia ixx="0.0032" ixy="0.0000" ixz="0.0000" iyy="0.0032" iyz="0.0000" izz="0.0032"/></inertial>
  </link>
  <link name="link_6">
    <collision><origin xyz="0 0 -0.07" rpy="0 0 0"/><geometry><sphere radius="0.095"/></geometry></collision>
    <inertial><origin xyz="0.0000 0.0000 -0.0700" rpy="0 0 0"/><mass value="1.245"/><inertia ixx="0.0045" ixy="0.0000" ixz="0.0000" iyy="0.0045" iyz="0.0000" izz="0.0045"/></inertial>
  </link>
  <link name="tool0">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.062"/></geometry></collision>
    <inertial><origin xyz="0.0000 0.0000 0.0000" rpy="0 0 0"/><mass value="0.346"/><inertia ixx="0.0005" ixy="0.0000" ixz="0.0000" iyy="0.0005" iyz="0.0000" izz="0.0005"/></inertial>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="0" velocity="2.722713633111154"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.30 0 0.675" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.705260340591211" upper="0.6108652381980153" effort="0" velocity="2.722713633111154"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.65 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.839724354387525" upper="1.1170107212763709" effort="0" velocity="2.722713633111154"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.15 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="0" velocity="5.759586531581287"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.60" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.2689280275926285" upper="2.2689280275926285" effort="0" velocity="5.759586531581287"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="0" velocity="10.733774899765245"/>
  </joint>
  <joint name="joint_tool0" type="fixed">
    <parent link="link_6"/><child link="tool0"/>
    <origin xyz="0 0 -0.14" rpy="3.141592653589793 0 0"/>
  </joint>
</robot>
