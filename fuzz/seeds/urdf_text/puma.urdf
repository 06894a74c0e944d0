<?xml version="1.0"?>
<!--
  The PUMA-like arm of Verotti et al. 2016, Table 2, written as URDF.

  Standard DH: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Joint i turns about z of frame i-1, so the
  fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) of row i is the origin of joint i+1 (xyz = "a_i 0 d_i",
  rpy = "alpha_i 0 0"), and that of row 6 is the fixed joint to tool0 (= DH frame 6, the point of eq. 86).

  row | d (m)  | a (m)  | alpha (deg) | k_p (N m/rad)
   1  | 0      | 0      |  90         | 550
   2  | 0      | 0.4318 |   0         | 470
   3  | 0.15   | 0.0203 | -90         | 630
   4  | 0.4318 | 0      |  90         | 770
   5  | 0      | 0      | -90         | 660
   6  | 0      | 0.2    |   0         | 530
-->
<robot name="puma_verotti2016">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="tool0"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <!-- row 1: d=0, a=0, alpha=90 deg -->
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <!-- row 2: d=0, a=0.4318, alpha=0 -->
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <!-- row 3: d=0.15, a=0.0203, alpha=-90 deg -->
    <origin xyz="0.0203 0 0.15" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <!-- row 4: d=0.4318, a=0, alpha=90 deg -->
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <!-- row 5: d=0, a=0, alpha=-90 deg -->
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="2"/>
  </joint>
  <joint name="tool0_fixed" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <!-- row 6: d=0, a=0.2, alpha=0: tool0 is DH frame 6 -->
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
