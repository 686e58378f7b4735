<?xml version="1.0"?>
<!-- Synthetic 6R arm for trajeto's URDF tests, written by scripts/oracle/make_any_arm_fixtures.py (seed 20250911); not a real robot.
     Random joint origins with full roll-pitch-yaw, unaligned unit axes, a fixed mount between the root and
     the arm, a fixed joint inside the chain (link_3 to link_3b), a side branch (camera_link), joint_1
     without <axis> (URDF default 1 0 0), joint_2 without <origin> (identity), elements out of order. -->
<robot name="random_6r">
  <joint name="link_2-camera" type="fixed">
    <parent link="link_2"/>
    <child link="camera_link"/>
    <origin xyz="0.2875 -0.2794 0.2201" rpy="1.5844 -1.8686 1.71"/>
  </joint>
  <link name="camera_link"/>
  <link name="world"/>
  <link name="base_link">
    <visual>
      <geometry>
        <box size="0.2 0.2 0.1"/>
      </geometry>
    </visual>
  </link>
  <joint name="world-base_link" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.156 0.2798 -0.1525" rpy="2.1603 2.4021 -2.328"/>
  </joint>
  <link name="link_1"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="-0.0738 0.0565 -0.1095" rpy="1.5412 1.1304 2.1082"/>
    <limit lower="-0.6712" upper="0.8285" effort="0" velocity="1"/>
  </joint>
  <link name="link_2"/>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0.6 0.8 0"/>
    <limit lower="-3.0442" upper="0.9765" effort="0" velocity="1"/>
  </joint>
  <link name="link_3"/>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="-0.0512 0.0594 -0.2687" rpy="-2.8068 -0.1511 -0.484"/>
    <axis xyz="0 -0.28 0.96"/>
    <limit lower="-3.0437" upper="1.3951" effort="0" velocity="1"/>
  </joint>
  <link name="link_3b"/>
  <joint name="link_3-link_3b" type="fixed">
    <parent link="link_3"/>
    <child link="link_3b"/>
    <origin xyz="-0.2518 -0.0817 0.1027" rpy="-0.3109 -1.9949 -2.0895"/>
  </joint>
  <link name="link_4"/>
  <joint name="joint_4" type="revolute">
    <parent link="link_3b"/>
    <child link="link_4"/>
    <origin xyz="-0.1947 -0.0303 0.1211" rpy="-2.765 -0.8152 -0.201"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2.5438" upper="2.52" effort="0" velocity="1"/>
  </joint>
  <link name="link_5"/>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.2853 0.1443 -0.2179" rpy="-0.4516 1.5866 -2.4747"/>
    <axis xyz="0.48 0.6 -0.64"/>
    <limit lower="-2.754" upper="2.0417" effort="0" velocity="1"/>
  </joint>
  <link name="link_6"/>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="-0.0599 -0.27 -0.2403" rpy="0.0493 -2.8207 0.0671"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3889" upper="1.6308" effort="0" velocity="1"/>
  </joint>
  <link name="tool0"/>
  <joint name="link_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.1878 0.0174 0.0955" rpy="1.9713 1.0868 -1.327"/>
  </joint>
</robot>
