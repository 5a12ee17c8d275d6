<?xml version="1.0"?>
<!-- A point-foot five-link walker in the form HZD tools ship (no ankle, rotor inertia in the
     transmissions), written by tools/make_paper_urdf.py with its point-foot option. -->
<robot name="point_foot_walker">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.1434" rpy="0 0 0"/>
      <mass value="17.05"/>
      <inertia ixx="1.518791302" ixy="0" ixz="0" iyy="1.518791302" iyz="0" izz="0.1518791302"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0 0.3125" rpy="0 0 0"/>
      <geometry><box size="0.12 0.25 0.625"/></geometry>
    </collision>
  </link>
  <joint name="left_hip" type="revolute">
    <parent link="torso"/>
    <child link="left_thigh"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="10"/>
  </joint>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.123" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.1471228" ixy="0" ixz="0" iyy="0.1471228" iyz="0" izz="0.014712280000000001"/>
    </inertial>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="10"/>
  </joint>
  <link name="left_shank">
    <inertial>
      <origin xyz="0 0 -0.163" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.014979199999999998" ixy="0" ixz="0" iyy="0.014979199999999998" iyz="0" izz="0.0014979199999999998"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="right_hip" type="revolute">
    <parent link="torso"/>
    <child link="right_thigh"/>
    <origin xyz="0 -0.1 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="10"/>
  </joint>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.123" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.1471228" ixy="0" ixz="0" iyy="0.1471228" iyz="0" izz="0.014712280000000001"/>
    </inertial>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="10"/>
  </joint>
  <link name="right_shank">
    <inertial>
      <origin xyz="0 0 -0.163" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.014979199999999998" ixy="0" ixz="0" iyy="0.014979199999999998" iyz="0" izz="0.0014979199999999998"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </collision>
  </link>
  <transmission name="left_hip_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_hip"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_hip_motor"><mechanicalReduction>50.0</mechanicalReduction><motorInertia>0.000332</motorInertia></actuator>
  </transmission>
  <transmission name="left_knee_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_knee"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_knee_motor"><mechanicalReduction>50.0</mechanicalReduction><motorInertia>0.000332</motorInertia></actuator>
  </transmission>
  <transmission name="right_hip_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_hip"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="right_hip_motor"><mechanicalReduction>50.0</mechanicalReduction><motorInertia>0.000332</motorInertia></actuator>
  </transmission>
  <transmission name="right_knee_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_knee"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="right_knee_motor"><mechanicalReduction>50.0</mechanicalReduction><motorInertia>0.000332</motorInertia></actuator>
  </transmission>
</robot>
