<?xml version="1.0"?>
<!-- motoman_mh12: a plain URDF written for the weldgen tests from the joint origins,
     axes and limits of ros-industrial/motoman@433be15 motoman_mh12_support/urdf/mh12_macro.xacro
     (as ../shared/arms/catalogue.md cites it); links without geometry. -->
<robot name="motoman_mh12">
  <link name="base_link"/>
  <link name="link_1_s"/>
  <link name="link_2_l"/>
  <link name="link_3_u"/>
  <link name="link_4_r"/>
  <link name="link_5_b"/>
  <link name="link_6_t"/>
  <link name="tool0"/>
  <joint name="joint_1_s" type="revolute">
    <parent link="base_link"/>
    <child link="link_1_s"/>
    <origin xyz="0 0 0.450" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="0" velocity="3.8397"/>
  </joint>
  <joint name="joint_2_l" type="revolute">
    <parent link="link_1_s"/>
    <child link="link_2_l"/>
    <origin xyz="0.155 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="2.7052" effort="0" velocity="3.4906"/>
  </joint>
  <joint name="joint_3_u" type="revolute">
    <parent link="link_2_l"/>
    <child link="link_3_u"/>
    <origin xyz="0 0 0.614" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.4835" upper="2.6179" effort="0" velocity="3.8397"/>
  </joint>
  <joint name="joint_4_r" type="revolute">
    <parent link="link_3_u"/>
    <child link="link_4_r"/>
    <origin xyz="0.640 0 0.200" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.1415" upper="3.1415" effort="0" velocity="7.1558"/>
  </joint>
  <joint name="joint_5_b" type="revolute">
    <parent link="link_4_r"/>
    <child link="link_5_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.3562" upper="2.3562" effort="0" velocity="7.1558"/>
  </joint>
  <joint name="joint_6_t" type="revolute">
    <parent link="link_5_b"/>
    <child link="link_6_t"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="0" velocity="10.6465"/>
  </joint>
  <joint name="joint_6_t-tool0" type="fixed">
    <parent link="link_6_t"/>
    <child link="tool0"/>
    <origin xyz="0.100 0 0" rpy="3.1415926 -1.570796 0"/>
  </joint>
</robot>
