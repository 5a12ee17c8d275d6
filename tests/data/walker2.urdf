<?xml version="1.0"?>
<!-- A five-link walker other than the paper's, written the way HZD toolkits write theirs: a planar base
     (x and z slides and a pitch hinge, all massless) above the torso, hips out of the walking plane,
     joint frames pitched at the zero configuration, axes of both signs, a battery fixed to the torso, a
     massless IMU frame, and the motors' rotor inertia and gear ratio in Drake-style transmissions.
     copwalk's tests import it (`copwalk robot from-urdf`) and cross-check the result with Pinocchio. -->
<robot name="walker2" xmlns:drake="http://drake.mit.edu">
  <link name="world"/>
  <link name="base_x"/>
  <link name="base_xz"/>
  <joint name="slide_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x"/>
    <axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="0" velocity="100"/>
  </joint>
  <joint name="slide_z" type="prismatic">
    <parent link="base_x"/>
    <child link="base_xz"/>
    <axis xyz="0 0 1"/>
    <limit lower="-100" upper="100" effort="0" velocity="100"/>
  </joint>
  <joint name="pitch" type="continuous">
    <parent link="base_xz"/>
    <child link="torso"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="torso">
    <inertial>
      <origin xyz="0.05 0 0.2" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.52" ixy="0" ixz="0.004" iyy="0.41" iyz="0" izz="0.18"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0.26" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.52"/></geometry>
    </visual>
  </link>
  <joint name="battery_mount" type="fixed">
    <parent link="torso"/>
    <child link="battery"/>
    <origin xyz="0.025 0 0.2" rpy="0 0 0"/>
  </joint>
  <link name="battery">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0.4 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <joint name="imu_mount" type="fixed">
    <parent link="torso"/>
    <child link="imu"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
  </joint>
  <link name="imu"/>

  <!-- left leg -->
  <joint name="hip_left" type="revolute">
    <parent link="torso"/>
    <child link="thigh_left"/>
    <origin xyz="0 0.12 0" rpy="0 0.2 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="120" velocity="12"/>
  </joint>
  <link name="thigh_left">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.08" iyz="0.001" izz="0.012"/>
    </inertial>
  </link>
  <joint name="knee_left" type="revolute">
    <parent link="thigh_left"/>
    <child link="shank_left"/>
    <origin xyz="0 0 -0.45" rpy="0 -0.5 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="120" velocity="12"/>
  </joint>
  <link name="shank_left">
    <inertial>
      <origin xyz="0 0 -0.18" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.035" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="ankle_left" type="revolute">
    <parent link="shank_left"/>
    <child link="foot_left"/>
    <origin xyz="0 0 -0.42" rpy="0 0.3 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="40" velocity="12"/>
  </joint>
  <link name="foot_left">
    <collision>
      <origin xyz="0.075 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.29 0.12 0.03"/></geometry>
    </collision>
  </link>

  <!-- right leg -->
  <joint name="hip_right" type="revolute">
    <parent link="torso"/>
    <child link="thigh_right"/>
    <origin xyz="0 -0.12 0" rpy="0 0.2 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="120" velocity="12"/>
  </joint>
  <link name="thigh_right">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="5.5"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.08" iyz="-0.001" izz="0.012"/>
    </inertial>
  </link>
  <joint name="knee_right" type="revolute">
    <parent link="thigh_right"/>
    <child link="shank_right"/>
    <origin xyz="0 0 -0.45" rpy="0 -0.5 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="120" velocity="12"/>
  </joint>
  <link name="shank_right">
    <inertial>
      <origin xyz="0 0 -0.18" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.035" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="ankle_right" type="revolute">
    <parent link="shank_right"/>
    <child link="foot_right"/>
    <origin xyz="0 0 -0.42" rpy="0 0.3 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="40" velocity="12"/>
  </joint>
  <link name="foot_right">
    <collision>
      <origin xyz="0.075 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.29 0.12 0.03"/></geometry>
    </collision>
  </link>

  <!-- hip and knee motors: 1.2e-4 kg m^2 rotors behind 50:1 gears, 0.3 kg m^2 at the joint -->
  <transmission name="hip_left_tr"><type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_left_motor"><drake:rotor_inertia value="1.2e-4"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
  <transmission name="knee_left_tr"><type>transmission_interface/SimpleTransmission</type>
    <joint name="knee_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="knee_left_motor"><drake:rotor_inertia value="1.2e-4"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
  <transmission name="hip_right_tr"><type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_right_motor"><drake:rotor_inertia value="1.2e-4"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
  <transmission name="knee_right_tr"><type>transmission_interface/SimpleTransmission</type>
    <joint name="knee_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="knee_right_motor"><drake:rotor_inertia value="1.2e-4"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
</robot>
