<?xml version="1.0"?>
<!-- World building, step 1 (report section 1.3.1): the OctoMap of worlds/<world_name>.world, sampled in PyBullet
     over the bounding box (world ENU, metres; defaults: centre (0, 0, 2.51), 20 x 20 x 5 m, leaf 0.1 m), written
     to worlds/octo/<world_name>.bt. The launch ends when the file is written (or on an error).
     roslaunch quad_control buildOcto.launch world_name:=<W> [center_x:=..] [size_x:=..] [leaf_size:=..] -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="octo_file" default="$(find quad_control)/worlds/octo/$(arg world_name).bt"/>
  <arg name="center_x" default="0.0"/>
  <arg name="center_y" default="0.0"/>
  <arg name="center_z" default="2.51"/>
  <arg name="size_x" default="20.0"/>
  <arg name="size_y" default="20.0"/>
  <arg name="size_z" default="5.0"/>
  <arg name="leaf_size" default="0.1"/>
  <!-- Ray lines per leaf side along each axis (n x n per leaf section). -->
  <arg name="rays_per_leaf" default="2"/>

  <node pkg="quad_control" type="build_octo" name="build_octo" output="screen" required="true">
    <param name="world" value="$(arg world_name)"/>
    <param name="output" value="$(arg octo_file)"/>
    <param name="center_x" value="$(arg center_x)"/>
    <param name="center_y" value="$(arg center_y)"/>
    <param name="center_z" value="$(arg center_z)"/>
    <param name="size_x" value="$(arg size_x)"/>
    <param name="size_y" value="$(arg size_y)"/>
    <param name="size_z" value="$(arg size_z)"/>
    <param name="leaf_size" value="$(arg leaf_size)"/>
    <param name="rays_per_leaf" value="$(arg rays_per_leaf)"/>
  </node>
</launch>
