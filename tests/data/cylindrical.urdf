<?xml version="1.0"?>
<!-- A cylindrical 3-DOF arm (yaw, lift, reach) to exercise prismatic joints and rpy
     origins: tip = Rz(q1) (0.2 + q3, 0, 0.3 + q2). The reach slide is declared along the
     local z axis of a frame pitched by +pi/2, which is the base x axis. -->
<robot name="cylindrical">
  <link name="base"/>
  <link name="column"/>
  <link name="carriage"/>
  <link name="slide"/>
  <link name="hand"/>

  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="column"/>
    <axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="1" velocity="1.0"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="column"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.5" effort="1" velocity="0.5"/>
  </joint>
  <joint name="reach" type="prismatic">
    <parent link="carriage"/>
    <child link="slide"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.6" effort="1"/>
  </joint>
  <joint name="hand_fixed" type="fixed">
    <parent link="slide"/>
    <child link="hand"/>
  </joint>
</robot>
