<?xml version="1.0"?>
<!-- Link names whose topic tokens collide: "l.sole" and "l_sole", "foot.left-1" and "foot_left_1". -->
<robot name="token_collision">
  <link name="base_link"/>
  <link name="l_sole"/>
  <link name="l.sole"/>
  <link name="foot.left-1"/>
  <link name="foot_left_1"/>
  <joint name="to_l_sole" type="fixed"><parent link="base_link"/><child link="l_sole"/></joint>
  <joint name="to_l_dot_sole" type="fixed"><parent link="base_link"/><child link="l.sole"/></joint>
  <joint name="to_foot_a" type="fixed"><parent link="base_link"/><child link="foot.left-1"/></joint>
  <joint name="to_foot_b" type="fixed"><parent link="base_link"/><child link="foot_left_1"/></joint>
</robot>
