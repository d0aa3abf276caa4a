<?xml version="1.0"?>
<!-- Planning alone (chapter 2): map server + APPlanner2D + Manager with the report's mission and the original's
     mission configuration. The trajectory is latched on /trajectory; /debugPath and /debugPathPoints are
     latched in frame worldNED; /planStatus tells the outcome.
     roslaunch quad_control planTest.launch [world_name:=arena] [rviz:=false] -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="rviz" default="false"/>

  <node pkg="quad_control" type="map_server" name="map_server" output="screen"
        args="$(find quad_control)/worlds/maps/$(arg world_name).yaml"/>

  <node pkg="quad_control" type="APPlanner2D" name="planner" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/planner.yaml"/>
  </node>

  <node pkg="quad_control" type="Manager" name="manager" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/mission.yaml"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find quad_control)/config/mission.rviz"/>
</launch>
