<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 for geodmp_drake, written from the published kinematic and inertial parameters
  (see shared reference iiwa14.md).  No meshes: visual and collision geometry are primitives only.

  * 7 revolute joints (axis z of the child frame) with position, velocity, effort and acceleration limits,
    viscous damping 0.5 N m s/rad, and gear ratio + rotor inertia (Drake adds the reflected inertia
    gear_ratio^2 * rotor_inertia to the mass-matrix diagonal).
  * Link inertias are the corrected values (link_2 / link_4 iyy and izz are not swapped).
  * Collision: the link_0 cylinder and the sphere set of the sphere-collision variant.  The collision
    geometry has no hydroelastic properties; load it into a plant with contact_model
    "hydroelastic_with_fallback" (robot-robot / robot-world pairs then use point contact).
  * Frames: iiwa_link_ee (x along the flange axis, 0.045 m beyond link_7), iiwa_link_ee_kuka (axes of
    link_7, at the flange face) and iiwa_frame_ee.
  * Collision filter group iiwa_wrist = {link_5, link_6, link_7}, ignoring itself.
-->
<robot name="iiwa14" xmlns:drake="http://drake.mit.edu">
  <material name="iiwa_grey"><color rgba="0.4 0.4 0.4 1.0"/></material>
  <material name="iiwa_orange"><color rgba="1.0 0.42 0.04 1.0"/></material>
  <material name="iiwa_dark"><color rgba="0.15 0.15 0.15 1.0"/></material>

  <link name="base"/>

  <link name="iiwa_link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="-0.015 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.139" length="0.17"/></geometry>
      <material name="iiwa_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.015 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.139" length="0.17"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.014 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.101" length="0.29"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0334 0.1975" rpy="0 0 0"/>
      <geometry><sphere radius="0.0796"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.0304"/>
    </inertial>
    <visual>
      <origin xyz="0 0.056 0.035" rpy="1.570796326794897 0 0"/>
      <geometry><cylinder radius="0.101" length="0.29"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.2032 -0.0021" rpy="0 0 0"/>
      <geometry><sphere radius="0.0660"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.0032 0.0524" rpy="0 0 0"/>
      <geometry><sphere radius="0.0796"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <visual>
      <origin xyz="0 0.025 0.137" rpy="0 0 0"/>
      <geometry><cylinder radius="0.092" length="0.29"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.0524 0.2135" rpy="0 0 0"/>
      <geometry><sphere radius="0.0606"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.0020 0.0379" rpy="0 0 0"/>
      <geometry><sphere radius="0.0660"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.0010 0.2149" rpy="0 0 0"/>
      <geometry><sphere radius="0.0680"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.0164"/>
    </inertial>
    <visual>
      <origin xyz="0 0.056 0.025" rpy="1.570796326794897 0 0"/>
      <geometry><cylinder radius="0.092" length="0.25"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.1788 -0.0019" rpy="0 0 0"/>
      <geometry><sphere radius="0.0664"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0039 0.0537" rpy="0 0 0"/>
      <geometry><sphere radius="0.0599"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <visual>
      <origin xyz="0 0.03 0.13" rpy="-0.3 0 0"/>
      <geometry><cylinder radius="0.07" length="0.29"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.0445 0.2151" rpy="0 0 0"/>
      <geometry><sphere radius="0.0528"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0001 0.0303" rpy="0 0 0"/>
      <geometry><sphere radius="0.0664"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0162 0.0075" rpy="0 0 0"/>
      <geometry><sphere radius="0.0634"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0162 0.0075" rpy="0 0 0"/>
      <geometry><sphere radius="0.0634"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.045"/></geometry>
      <material name="iiwa_dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0013 -0.0016" rpy="0 0 0"/>
      <geometry><sphere radius="0.0529"/></geometry>
    </collision>
  </link>

  <!-- Massless frames at the flange. -->
  <link name="iiwa_link_ee_kuka"/>
  <link name="iiwa_link_ee"/>
  <frame link="iiwa_link_ee" name="iiwa_frame_ee" xyz="0.09 0 0" rpy="3.141592653589793 0 1.570796326794897"/>

  <joint name="iiwa_base_joint" type="fixed">
    <parent link="base"/>
    <child link="iiwa_link_0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="320" velocity="1.4835298641951802" drake:acceleration="8.57"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.570796326794897 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="320" velocity="1.4835298641951802" drake:acceleration="8.57"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.570796326794897 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="176" velocity="1.7453292519943295" drake:acceleration="8.74"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="176" velocity="1.3089969389957472" drake:acceleration="11.36"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.570796326794897 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="110" velocity="2.2689280275926285" drake:acceleration="12.23"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="40" velocity="2.356194490192345" drake:acceleration="15.72"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.570796326794897 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="40" velocity="2.356194490192345" drake:acceleration="15.72"/>
    <dynamics damping="0.5"/>
  </joint>

  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee_kuka"/>
    <origin xyz="0 0 0.045" rpy="3.141592653589793 3.141592653589793 3.141592653589793"/>
  </joint>

  <joint name="tool0_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 -1.570796326794897 0"/>
  </joint>

  <!-- Motors: gear ratio and rotor inertia (reflected inertia = ratio^2 * rotor inertia). -->
  <transmission name="iiwa_tran_1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_1">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="1.321e-4"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_2"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_2">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="1.321e-4"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_3"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_3">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="1.321e-4"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_4"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_4">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="1.321e-4"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_5"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_5">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0"/>
      <drake:rotor_inertia value="1.321e-4"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_6"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_6">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="4.54e-5"/>
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_7">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_7"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="iiwa_motor_7">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0"/>
      <drake:rotor_inertia value="4.54e-5"/>
    </actuator>
  </transmission>

  <drake:collision_filter_group name="iiwa_wrist">
    <drake:member link="iiwa_link_5"/>
    <drake:member link="iiwa_link_6"/>
    <drake:member link="iiwa_link_7"/>
    <drake:ignored_collision_filter_group name="iiwa_wrist"/>
  </drake:collision_filter_group>
</robot>
