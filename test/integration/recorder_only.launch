<?xml version="1.0"?>
<!-- For test_launch_faults: a map server and a recorder of its latched /map, nothing else (kill -9 of roslaunch). -->
<launch>
  <arg name="record"/>
  <node pkg="quad_control" type="map_server" name="map_server" args="$(find quad_control)/worlds/maps/arena.yaml"/>
  <node pkg="quad_control" type="bag_recorder" name="recorder" output="screen" required="true"
        args="-O $(arg record) /map /map_metadata"/>
</launch>
