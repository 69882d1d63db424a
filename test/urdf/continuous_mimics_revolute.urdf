<?xml version="1.0"?>
<!-- A parallelogram-style mimic Pinocchio's native mimic cannot build: the continuous joint
     "roller" follows the revolute joint "crank" as roller = -1.5 crank + 0.3. -->
<robot name="continuous_mimics_revolute">
  <link name="base_link"/>
  <link name="crank_link"/>
  <link name="roller_link"/>
  <link name="pad"/>
  <joint name="crank" type="revolute">
    <parent link="base_link"/><child link="crank_link"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="roller" type="continuous">
    <parent link="crank_link"/><child link="roller_link"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="crank" multiplier="-1.5" offset="0.3"/>
  </joint>
  <joint name="wrist" type="prismatic">
    <parent link="roller_link"/><child link="pad"/>
    <origin xyz="0.2 0.05 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
