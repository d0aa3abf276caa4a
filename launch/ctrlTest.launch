<?xml version="1.0"?>
<!-- Controller test (docs/ROS_API.md, ctrlTest.launch): the simulator on the arena and a controller flying a
     short hand-made trajectory from the UAV's ground pose at ENU (0, -9) = NED (-9, 0): take-off to 1 m, hover,
     a move north with a quarter yaw turn, a move east, descent to 5 cm, landing and motors off, in a 1 N wind.
     roslaunch quad_control ctrlTest.launch [controller:=PController|Controller] [rtf:=1.0] [gui:=false]
       [wind:=true] -->
<launch>
  <arg name="controller" default="PController"/>
  <arg name="rtf" default="1.0"/>
  <arg name="gui" default="false"/>
  <arg name="wind" default="true"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam command="load" file="$(find quad_control)/config/wind.yaml"/>
  <param name="wind/enabled" value="$(arg wind)"/>

  <node pkg="quad_control" type="Simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find quad_control)/config/simulator.yaml"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="rtf" value="$(arg rtf)"/>
  </node>

  <node pkg="quad_control" type="$(arg controller)" name="controller" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/controller.yaml"/>
    <param name="plotTrajectory" value="true"/>
  </node>

  <!-- x, y, z [m] world NED and yaw [rad]; the spawn heading is pi/2 (facing east). -->
  <node pkg="quad_control" type="ctrl_trajectory" name="ctrl_trajectory" output="screen">
    <rosparam param="poses">[[-9.0, 0.0, -1.0, 1.5708],
                             [-7.0, 0.0, -1.0, 0.0],
                             [-7.0, 1.0, -1.0, 0.0],
                             [-7.0, 1.0, -0.05, 0.0]]</rosparam>
    <param name="steady_time" value="1.0"/>
  </node>
</launch>
