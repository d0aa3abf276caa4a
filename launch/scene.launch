<?xml version="1.0"?>
<!-- The scene alone (report section 1.3): the PyBullet simulator with a world from worlds/ and the Hummingbird
     on the ground at ENU (0, -9), motors off, publishing /clock, odometry and TF; no controller needed.
     roslaunch quad_control scene.launch [world_name:=arena] [gui:=false] [rtf:=1.0] [wind:=false] -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="gui" default="false"/>
  <arg name="rtf" default="1.0"/>
  <arg name="wind" default="false"/>

  <param name="/use_sim_time" value="true"/>

  <!-- Wind of table 1.1 (global parameters, as the original WindPlugin read them); off unless wind:=true. -->
  <rosparam command="load" file="$(find quad_control)/config/wind.yaml"/>
  <param name="wind/enabled" value="$(arg wind)"/>

  <node pkg="quad_control" type="Simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find quad_control)/config/simulator.yaml"/>
    <param name="world" value="$(arg world_name)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="rtf" value="$(arg rtf)"/>
  </node>
</launch>
