<?xml version="1.0"?>
<!-- RViz on a mission (config/mission.rviz): the Hummingbird drawn from its URDF, the flown trail, the
     waypoints with labels, the desired point, the world's OctoMap voxels, the map and the plan, and the
     "2D Nav Goal" tool (/move_base_simple/goal).
     main.launch includes it with rviz:=true; replay.launch with replay:=true (a bag holds no /tf: the
     visualiser rebuilds world -> hummingbird/base_link from the recorded odometry).
     roslaunch quad_control rviz.launch [world_name:=arena] [replay:=false] [rviz:=true]  -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="replay" default="false"/>
  <arg name="rviz" default="true"/>

  <param name="robot_description" textfile="$(find quad_control)/worlds/hummingbird/hummingbird.urdf"/>
  <!-- The URDF's links are base_link and rotor_i; the simulator's body frame is hummingbird/base_link: the
       prefix makes the rotors hummingbird/rotor_i (fixed joints: /tf_static, once). RViz's RobotModel has
       the same TF Prefix. -->
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="tf_prefix" value="hummingbird"/>
  </node>

  <node pkg="quad_control" type="mission_visualizer" name="visualizer" output="screen">
    <param name="world" value="$(arg world_name)"/>
    <param name="publish_tf" value="$(arg replay)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find quad_control)/config/mission.rviz"/>
</launch>
