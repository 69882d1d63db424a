<?xml version="1.0"?>
<!-- A planar joint: three degrees of freedom that sensor_msgs/JointState cannot drive. -->
<robot name="planar_joint">
  <link name="base_link"/>
  <link name="slider"/>
  <joint name="table" type="planar">
    <parent link="base_link"/><child link="slider"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
