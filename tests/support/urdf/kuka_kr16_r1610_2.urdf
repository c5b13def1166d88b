<?xml version="1.0"?>
<!-- kuka_kr16_r1610_2: a plain URDF written for the weldgen tests from the joint origins,
     axes and limits of kroshu/kuka_robot_descriptions@7766e92 kuka_cybertech_support/urdf/kr16_r1610_2_macro.xacro
     (as ../shared/arms/catalogue.md cites it); links without geometry. -->
<robot name="kuka_kr16_r1610_2">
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
    <origin xyz="0.0 0.0 0.3127" rpy="3.141592653589793 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.2288591125" upper="3.2288591125" effort="0" velocity="3.4906585"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.16 0.0 -0.2073" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.2288591125" upper="1.1344640125" effort="0" velocity="3.05432619"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.78 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.408554365" upper="3.0543261875" effort="0" velocity="3.31612558"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.427 -0.15 0.0" rpy="1.5707963267948966 -0.0 -1.5707963267948966"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.108652375" upper="6.108652375" effort="0" velocity="7.50491578"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.0 0.0 -0.228" rpy="0.0 1.5707963267948966 1.5707963267948966"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.268928025" upper="2.268928025" effort="0" velocity="7.50491578"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.153 0.0 0.0" rpy="1.5707963267948966 -0.0 -1.5707963267948966"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.108652375" upper="6.108652375" effort="0" velocity="10.99557429"/>
  </joint>
  <joint name="link6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.0" rpy="3.141592653589793 1.2246467991473532E-16 3.141592653589793"/>
  </joint>
</robot>
