<?xml version="1.0"?>
<!-- abb_irb1600_6_12: a plain URDF written for the weldgen tests from the joint origins,
     axes and limits of ros-industrial/abb_experimental@20b9cf8 abb_irb1600_support/urdf/irb1600_6_12_macro.xacro
     (as ../shared/arms/catalogue.md cites it); links without geometry. -->
<robot name="abb_irb1600_6_12">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="2.6179938779914944"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.15 0 0.4865" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0995574287564276" upper="1.9198621771937625" effort="0" velocity="2.792526803190927"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.475" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-4.101523742186674" upper="0.9599310885968813" effort="0" velocity="2.9670597283903604"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="0" velocity="5.585053606381854"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007128639793479" upper="2.007128639793479" effort="0" velocity="6.981317007977318"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" effort="0" velocity="7.853981633974483"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
