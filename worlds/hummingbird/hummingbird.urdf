<?xml version="1.0"?>
<!-- AscTec Hummingbird (RotorS values). The single source of the vehicle's masses, inertias and rotor
     positions; rotor and motor constants are in config/hummingbird.yaml. Frame: base_link FLU. -->
<robot name="hummingbird">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.007" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.012"/>
    </inertial>
    <visual>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
      <material name="grey"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
    <visual>
      <geometry><box size="0.36 0.02 0.01"/></geometry>
    </visual>
    <visual>
      <geometry><box size="0.02 0.36 0.01"/></geometry>
    </visual>
    <!-- Collision shapes: the central body, the four rotor discs (in the rotor links) and four landing feet.
         The feet (1 cm spheres, their bottoms 3 cm below the base, as the old 0.44 m box's: the resting height
         is unchanged) sit between the arms, 0.17 m from the centre. A foot is lower than every rotor tip
         (0.27 m out, its disc's bottom 7.5 mm up) for a tilt up to 0.247 rad towards an arm (the worst
         direction) and 0.673 rad towards a foot: a vehicle hovering into a wind of up to 1.77 N from along an
         arm (5.60 N from a diagonal; tilt atan(F / m g)) touches down on a foot; in a stronger wind a rotor tip
         can touch first. quad_control/ground.py computes it from these shapes, bench/bench_ground_geometry.py
         prints it per direction (2.6 cm longer legs would keep the feet lowest in 3 N from any side). -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.12 0.12 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.12 0.12 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.12 -0.12 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.12 -0.12 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <!-- Contact of the frame and landing skids with the ground, as PyBullet reads it (quad_control/vehicle.py
         reads it too: VehicleModel.lateral_friction). Bullet multiplies the two bodies' coefficients: 1.6 on a
         floor of 0.5 (PyBullet's default, the floor of every world here) gives 0.8, rubber skids on a hard
         floor, so the 0.716 kg vehicle at rest holds against 0.8 m g = 5.6 N of wind (the sweep's winds are
         at most 3 N). Restitution 0: the skids do not bounce. -->
    <contact>
      <lateral_friction value="1.6"/>
      <restitution value="0.0"/>
    </contact>
  </link>
  <!-- front rotor -->
  <link name="rotor_0">
    <inertial>
      <mass value="0.009"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="3.0e-5"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
      <material name="rotor_0_color"><color rgba="1 0 0 1"/></material>
    </visual>
    <collision>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
    </collision>
  </link>
  <joint name="rotor_0_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_0"/>
    <origin xyz="0.17 0 0.01" rpy="0 0 0"/>
  </joint>
  <!-- left rotor -->
  <link name="rotor_1">
    <inertial>
      <mass value="0.009"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="3.0e-5"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
      <material name="rotor_1_color"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
    </collision>
  </link>
  <joint name="rotor_1_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0 0.17 0.01" rpy="0 0 0"/>
  </joint>
  <!-- back rotor -->
  <link name="rotor_2">
    <inertial>
      <mass value="0.009"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="3.0e-5"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
      <material name="rotor_2_color"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
    </collision>
  </link>
  <joint name="rotor_2_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="-0.17 0 0.01" rpy="0 0 0"/>
  </joint>
  <!-- right rotor -->
  <link name="rotor_3">
    <inertial>
      <mass value="0.009"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="3.0e-5"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
      <material name="rotor_3_color"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><cylinder radius="0.1" length="0.005"/></geometry>
    </collision>
  </link>
  <joint name="rotor_3_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="0 -0.17 0.01" rpy="0 0 0"/>
  </joint>
</robot>
