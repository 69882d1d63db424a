<?xml version="1.0"?>
<!-- Names shared the way real URDFs share them: the link "gripper" behind the joint "gripper",
     and the fixed joint "tool" next to the link "tool". -->
<robot name="shared_names">
  <link name="base_link"/>
  <link name="arm"/>
  <link name="gripper"/>
  <link name="tool"/>
  <link name="tool_tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="gripper" type="revolute">
    <parent link="arm"/><child link="gripper"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="gripper"/><child link="tool"/>
    <origin xyz="0.1 0 0"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="tool"/><child link="tool_tip"/>
    <origin xyz="0.05 0.02 0"/>
  </joint>
</robot>
