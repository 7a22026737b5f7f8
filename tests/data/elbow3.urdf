<?xml version="1.0"?>
<!-- A 3-DOF anthropomorphic arm with the kinematics of the catalog model "elbow3" at its
     defaults (d1 = 0.5, l2 = 1.0, l3 = 0.8): yaw about z (continuous), shoulder and elbow
     pitch about -y (positive angles raise the arm). The tree also holds a side branch
     and a floating joint that are not on the world -> tool chain. -->
<robot name="elbow3">
  <link name="world"/>
  <link name="base_link"/>
  <link name="turret"/>
  <link name="upper_arm"/>
  <link name="forearm"/>
  <link name="tool"/>
  <link name="sensor"/>
  <link name="marker"/>

  <joint name="base_fixed" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <joint name="yaw" type="continuous">
    <parent link="base_link"/>
    <child link="turret"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" velocity="1.5"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="2.5" effort="10" velocity="1.2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="2.8" effort="10" velocity="1.8"/>
  </joint>
  <joint name="tool_fixed" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="sensor_fixed" type="fixed">
    <parent link="turret"/>
    <child link="sensor"/>
    <origin xyz="0.1 0 0.3" rpy="0 0 1.0"/>
  </joint>
  <joint name="marker_free" type="floating">
    <parent link="world"/>
    <child link="marker"/>
  </joint>
</robot>
