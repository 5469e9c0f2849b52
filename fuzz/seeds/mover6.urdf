<?xml version="1.0"?>
<!-- The CPR Mover6 as the lab's CPRMover6.urdf describes it (see docs/urdf.md): six continuous
     joints with <limit effort="100" velocity="30"/> and no position bounds. The real arm's joint
     limits are enforced by its driver; armlab's built-in `mover6` carries them, this file does not. -->
<robot name="CPRMover6">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <joint name="joint1" type="continuous">
    <origin xyz="0 0 0.130" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 -1"/>
    <limit effort="100" velocity="30"/>
  </joint>
  <joint name="joint2" type="continuous">
    <origin xyz="0 0 0.0625" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" velocity="30"/>
  </joint>
  <joint name="joint3" type="continuous">
    <origin xyz="0 0 0.190" rpy="0 1.57079632679 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" velocity="30"/>
  </joint>
  <joint name="joint4" type="continuous">
    <origin xyz="-0.06 0 0" rpy="0 0 0"/>
    <parent link="link3"/>
    <child link="link4"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" velocity="30"/>
  </joint>
  <joint name="joint5" type="continuous">
    <origin xyz="0 0 0.290" rpy="0 0 0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" velocity="30"/>
  </joint>
  <joint name="joint6" type="continuous">
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <parent link="link5"/>
    <child link="link6"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" velocity="30"/>
  </joint>
</robot>
