<?xml version="1.0"?>
<!-- Flying an unknown world: no prior map. The simulator's LIDAR scans, the OctoMapper builds the OctoMap and
     its 2D /map in flight, the Explorer asks APPlanner2D for a plan over the current map (unknown as free for
     the route) and replans when the rest of the trajectory becomes unsafe; the UAV takes off at the world's
     spawn (config/simulator.yaml), flies to the goal at its altitude and lands there. The mission monitor
     writes evaluation.json (completed only if the goal was reached, landed on, and nothing collided); the
     final map (explored.bt, explored.yaml + .pgm) is saved in output_dir.
     roslaunch quad_control explore.launch [world_name:=arena] [goal_x:=6.0] [goal_y:=0.0] [goal_z:=-1.0]
       [goal_yaw:=0.0] (world NED, the frame of the Manager's waypoints) [controller:=PController|Controller]
       [wind:=true] [model_scale:=0.9] [rtf:=1.0] [exit_on_done:=false] [record:=] [output_dir:=] [gui:=false]
       [rviz:=false] [map_origin_x:=-10] [map_origin_y:=-10] [map_width:=201] [map_height:=201]
       [map_min_z:=-goal_z-0.5] [map_max_z:=-goal_z+0.5]
     `rosrun quad_control launch_checked quad_control explore.launch ...` exits 0 only when the mission
     completed. -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="goal_x" default="6.0"/>
  <arg name="goal_y" default="0.0"/>
  <arg name="goal_z" default="-1.0"/>
  <arg name="goal_yaw" default="0.0"/>
  <arg name="controller" default="PController"/>
  <arg name="wind" default="true"/>
  <arg name="model_scale" default="0.9"/>
  <arg name="rtf" default="1.0"/>
  <arg name="exit_on_done" default="false"/>
  <arg name="record" default=""/>
  <arg name="output_dir" default=""/>
  <arg name="gui" default="false"/>
  <arg name="rviz" default="false"/>
  <!-- The 2D map's extent (world ENU): the arena's 20 x 20 m by default. -->
  <arg name="map_origin_x" default="-10.0"/>
  <arg name="map_origin_y" default="-10.0"/>
  <arg name="map_width" default="201"/>
  <arg name="map_height" default="201"/>
  <!-- The projected height band: the cruise altitude -goal_z +- 0.5 m (the octree stores only this band: the
       projection's cost is per leaf). -->
  <arg name="map_min_z" default="$(eval -float(arg('goal_z')) - 0.5)"/>
  <arg name="map_max_z" default="$(eval -float(arg('goal_z')) + 0.5)"/>
  <arg if="$(eval controller not in ('PController', 'Controller'))" name="_check_controller"
       value="$(eval arg('controller:=' + controller + ' is unknown (PController or Controller)'))"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam command="load" file="$(find quad_control)/config/wind.yaml"/>
  <param name="wind/enabled" value="$(arg wind)"/>

  <node pkg="quad_control" type="Simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find quad_control)/config/simulator.yaml"/>
    <param name="world" value="$(arg world_name)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="rtf" value="$(arg rtf)"/>
    <param name="wait_for_controller" value="true"/>
    <rosparam param="wait_for_nodes" if="$(eval record == '')">[mission_monitor]</rosparam>
    <rosparam param="wait_for_nodes" unless="$(eval record == '')">[mission_monitor, recorder]</rosparam>
    <param name="clock_rate" value="100"/>
    <param name="lidar" value="true"/>
    <!-- 0.8 deg instead of the unit's 0.4: 72 rays per step instead of 144 (bench/bench_explore.py measures the
         cast against the step), still a ray every 0.11 m at the mapper's 8 m. -->
    <param name="lidar_horizontal_step" value="0.8"/>
  </node>

  <node pkg="quad_control" type="OctoMapper" name="octomapper" output="screen" required="true">
    <param name="output_dir" value="$(arg output_dir)"/>
    <!-- 2 scans per simulated second, every other ray: the integration is the mapping's cost (per ray). -->
    <param name="integrate_rate" value="2.0"/>
    <param name="decimation" value="2"/>
    <param name="origin_x" value="$(arg map_origin_x)"/>
    <param name="origin_y" value="$(arg map_origin_y)"/>
    <param name="width" value="$(arg map_width)"/>
    <param name="height" value="$(arg map_height)"/>
    <param name="min_z" value="$(arg map_min_z)"/>
    <param name="max_z" value="$(arg map_max_z)"/>
  </node>

  <node pkg="quad_control" type="APPlanner2D" name="planner" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/planner.yaml"/>
    <!-- The route may cross unexplored space; the Explorer keeps unknown out of the near part. -->
    <param name="unknownIsOccupied" value="false"/>
  </node>

  <node pkg="quad_control" type="$(arg controller)" name="controller" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/controller.yaml"/>
    <param name="model_scale" value="$(arg model_scale)"/>
  </node>

  <node pkg="quad_control" type="Explorer" name="explorer" output="screen" required="true">
    <param name="goal_x" value="$(arg goal_x)"/>
    <param name="goal_y" value="$(arg goal_y)"/>
    <param name="goal_z" value="$(arg goal_z)"/>
    <param name="goal_yaw" value="$(arg goal_yaw)"/>
  </node>

  <node pkg="quad_control" type="mission_monitor" name="mission_monitor" output="screen" required="true">
    <param name="exit_on_done" value="$(arg exit_on_done)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>

  <group if="$(eval record != '')">
    <node pkg="quad_control" type="bag_recorder" name="recorder" output="screen" required="true"
          args="-O $(arg record) /hummingbird/command/wrenchNED /hummingbird/reference /trajectory
                /planRequest /planStatus /explorer/status /map /hummingbird/collision /hummingbird/fault
                /hummingbird/controller_state /mission/result /tf_static /hummingbird/odometryNED"/>
  </group>

  <include if="$(arg rviz)" file="$(find quad_control)/launch/rviz.launch">
    <arg name="world_name" value="$(arg world_name)"/>
  </include>
</launch>
