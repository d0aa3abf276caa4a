<?xml version="1.0"?>
<!-- RViz on a mission (config/mission.rviz): the Hummingbird drawn from its URDF, the flown trail, the
     waypoints with labels, the desired point, the world's OctoMap voxels, the map and the plan, and the
     "2D Nav Goal" tool (/move_base_simple/goal).
     main.launch includes it with rviz:=true; replay.launch with replay:=true (a bag holds no /tf: the
     visualiser rebuilds world -> hummingbird/base_link from the recorded odometry).
     main.launch planner:=APPlanner3D passes config/mission3d.rviz: the same displays seen from above the
     south-east corner, where the heights of a 3D plan show.
     roslaunch quad_control rviz.launch [world_name:=arena] [replay:=false] [rviz:=true] [config:=FILE.rviz]  -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="replay" default="false"/>
  <arg name="rviz" default="true"/>
  <arg name="config" default="$(find quad_control)/config/mission.rviz"
       doc="RViz view: config/mission.rviz, config/mission3d.rviz (the 3D mission's view) or a file of yours"/>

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

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)"/>
</launch>
