<?xml version="1.0"?>
<!-- A gripper-like mimic: "follower" = 2 * "leader" + 0.1; the follower's name sorts first. -->
<robot name="mimic_joint">
  <link name="base_link"/>
  <link name="palm"/>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <joint name="wrist" type="revolute">
    <parent link="base_link"/><child link="palm"/>
    <origin xyz="0 0 0.3"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="leader" type="revolute">
    <parent link="palm"/><child link="finger_b"/>
    <origin xyz="0 0.05 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="a_follower" type="revolute">
    <parent link="palm"/><child link="finger_a"/>
    <origin xyz="0 -0.05 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="leader" multiplier="2" offset="0.1"/>
  </joint>
</robot>
