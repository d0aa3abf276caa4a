<?xml version="1.0"?>
<!-- World building, step 2 (report section 1.3.1): projects the occupied leaves of worlds/octo/<world_name>.bt
     with heights in [min_z, max_z] m onto the ground and saves worlds/maps/<world_name>.{pgm,yaml} in
     map_server's format. The map's resolution, size (cells) and origin default to the octree's box (empty
     args); the launch ends when the map is written (or on an error). Then run `fixMap.py <world_name>`.
     roslaunch quad_control buildMap.launch world_name:=<W> [min_z:=0.1] [max_z:=4.9] [resolution:=..]
               [width:=..] [height:=..] [origin_x:=.. origin_y:=..] -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="octo_file" default="$(find quad_control)/worlds/octo/$(arg world_name).bt"/>
  <arg name="map_file" default="$(find quad_control)/worlds/maps/$(arg world_name)"/>
  <arg name="min_z" default="0.1"/>
  <arg name="max_z" default="4.9"/>
  <arg name="resolution" default=""/>
  <arg name="width" default=""/>
  <arg name="height" default=""/>
  <arg name="origin_x" default=""/>
  <arg name="origin_y" default=""/>

  <node pkg="quad_control" type="build_map" name="build_map" output="screen" required="true">
    <param name="world" value="$(arg world_name)"/>
    <param name="octomap" value="$(arg octo_file)"/>
    <param name="output" value="$(arg map_file)"/>
    <param name="occupancy_min_z" value="$(arg min_z)"/>
    <param name="occupancy_max_z" value="$(arg max_z)"/>
    <param if="$(eval arg('resolution') != '')" name="resolution" value="$(arg resolution)"/>
    <param if="$(eval arg('width') != '')" name="width" value="$(arg width)"/>
    <param if="$(eval arg('height') != '')" name="height" value="$(arg height)"/>
    <param if="$(eval arg('origin_x') != '')" name="origin_x" value="$(arg origin_x)"/>
    <param if="$(eval arg('origin_y') != '')" name="origin_y" value="$(arg origin_y)"/>
  </node>
</launch>
