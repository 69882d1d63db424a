<?xml version="1.0"?>
<!-- Revolute (z), prismatic (x), continuous (y) and fixed joints, with poses easy to write by hand. -->
<robot name="closed_form">
  <link name="base_link"/>
  <link name="imu"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="tip"/>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/><child link="imu"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="j_rev" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j_pri" type="prismatic">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j_cont" type="continuous">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/><child link="tip"/>
    <origin xyz="0.2 0 0"/>
  </joint>
</robot>
