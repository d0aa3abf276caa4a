<?xml version="1.0"?>
<!-- Landing test (docs/ROS_API.md, landingTest.launch): take-off from the ground at NED (-9, 0) to 1 m, hover,
     and at the end of the trajectory the controller's landing phase (landing: true) descends the whole metre
     at landing_speed, detects the touchdown and switches the motors off, in a 1 N wind.
     roslaunch quad_control landingTest.launch [controller:=PController|Controller] [rtf:=1.0] [gui:=false]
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
    <param name="landing" value="true"/>
  </node>

  <node pkg="quad_control" type="ctrl_trajectory" name="ctrl_trajectory" output="screen">
    <rosparam param="poses">[[-9.0, 0.0, -1.0, 1.5708]]</rosparam>
    <param name="steady_time" value="2.0"/>
  </node>
</launch>
