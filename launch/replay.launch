<?xml version="1.0"?>
<!-- Replay of a recorded mission (main.launch record:=PATH) in RViz, as it was seen live: rosbag play with
     the bag's clock, the map, the plan and the waypoints from the bag, the UAV drawn at the pose of the
     recorded odometry (the visualiser rebuilds world -> hummingbird/base_link: the bag holds no /tf), its
     trail and the desired point.
     roslaunch quad_control replay.launch bag:=PATH [rate:=1.0] [delay:=3.0] [world_name:=arena]
       [rviz:=true]
     rate: playback speed (no start offset: rosbag play would skip the latched map and plan stored at the
     bag's first instant); delay: wall seconds between advertising the topics and the first message (the
     subscribers connect meanwhile); world_name: the world whose OctoMap is drawn (a bag does not name it). -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="delay" default="3.0"/>
  <arg name="world_name" default="arena"/>
  <arg name="rviz" default="true"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="rosbag" type="play" name="player" output="screen"
        args="--clock --quiet -d $(arg delay) -r $(arg rate) $(arg bag)"/>

  <include file="$(find quad_control)/launch/rviz.launch">
    <arg name="world_name" value="$(arg world_name)"/>
    <arg name="replay" value="true"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
