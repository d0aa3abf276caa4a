<?xml version="1.0"?>
<!-- The report's whole mission (section 3.5): the PyBullet simulator on the arena with the UAV at ENU (0, -9),
     the map server, APPlanner2D, PController (or Controller) with its model 10% under the truth, the Manager
     with the mission's waypoints, and a 1 N wind along world x.
     roslaunch quad_control main.launch [world_name:=arena] [controller:=PController|Controller] [gui:=false]
       [rviz:=false] [record:=/path/to/bag] [rtf:=1.0] [exit_on_done:=false] [output_dir:=] [wind:=true]
       [clock_rate:=100] [mission:=$(find quad_control)/config/mission.yaml]
       [map:=worlds/maps/<world_name>.yaml] [wind_fx:= wind_fy:= wind_fz:=] [model_scale:=] [controller_params:=]
     The simulator, the map server, the mission monitor and the recorder are required: if one of them ends (a
     bad world or map file, a bag path that cannot be written), the launch ends with it. With exit_on_done the
     monitor ends the launch when the UAV is at rest after motors off; `rosrun quad_control launch_checked
     quad_control main.launch ...` (script/run_mission.sh does) exits non-zero when the mission is not
     completed or a required node failed, which roslaunch itself never does.  -->
<launch>
  <arg name="world_name" default="arena"/>
  <arg name="controller" default="PController"/>
  <arg name="gui" default="false"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default=""/>
  <arg name="rtf" default="1.0"/>
  <arg name="exit_on_done" default="false"/>
  <arg name="output_dir" default=""/>
  <arg name="wind" default="true"/>
  <arg name="clock_rate" default="100"/>
  <!-- The Manager's waypoints (x<i>, y<i>, z<i>, yaw<i>, steadyTime<i>; world NED). -->
  <arg name="mission" default="$(find quad_control)/config/mission.yaml"/>
  <!-- Overrides for flights replayed from a campaign (rosrun quad_control campaign): the map served (a world
       given as a path has no map in worlds/maps/), the wind force [N, world ENU] and the controller's model
       scale (empty: config/wind.yaml's and config/controller.yaml's), a YAML of controller parameters. -->
  <arg name="map" default="$(find quad_control)/worlds/maps/$(arg world_name).yaml"/>
  <arg name="wind_fx" default=""/>
  <arg name="wind_fy" default=""/>
  <arg name="wind_fz" default=""/>
  <arg name="model_scale" default=""/>
  <arg name="controller_params" default=""/>
  <!-- An unknown controller type fails here, in one line, instead of a simulator waiting for its answers. -->
  <arg if="$(eval controller not in ('PController', 'Controller'))" name="_check_controller"
       value="$(eval arg('controller:=' + controller + ' is unknown (PController or Controller)'))"/>

  <param name="/use_sim_time" value="true"/>

  <!-- Wind of table 1.1: global parameters, as the original WindPlugin read them. -->
  <rosparam command="load" file="$(find quad_control)/config/wind.yaml"/>
  <param name="wind/enabled" value="$(arg wind)"/>
  <param if="$(eval wind_fx != '')" name="wind/fx" type="double" value="$(arg wind_fx)"/>
  <param if="$(eval wind_fy != '')" name="wind/fy" type="double" value="$(arg wind_fy)"/>
  <param if="$(eval wind_fz != '')" name="wind/fz" type="double" value="$(arg wind_fz)"/>

  <node pkg="quad_control" type="Simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find quad_control)/config/simulator.yaml"/>
    <param name="world" value="$(arg world_name)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="rtf" value="$(arg rtf)"/>
    <!-- Start the clock only once the controller answers: every run then flies from the same state. -->
    <param name="wait_for_controller" value="true"/>
    <!-- ...and only once the observers receive all their topics: a monitor or a recorder that connects late
         (a loaded machine, a slow import) would miss the flight's first messages. -->
    <rosparam param="wait_for_nodes" if="$(eval record == '')">[mission_monitor]</rosparam>
    <rosparam param="wait_for_nodes" unless="$(eval record == '')">[mission_monitor, recorder]</rosparam>
    <!-- Every node of this graph takes its per-step time from message stamps: a 100 Hz /clock spares each
         step the writes to, and the wake-up of, every /clock subscriber (rosout among them). -->
    <param name="clock_rate" value="$(arg clock_rate)"/>
  </node>

  <!-- Every node but the simulator and the controller reads /clock and its 1 kHz streams in batches
       (quad_control.ros.wire): a subscriber woken for each message costs the lockstep loop's writes about
       18 us instead of 1 us. The controller's time is the stamp of the odometry it answers. -->
  <node pkg="quad_control" type="map_server" name="map_server" output="screen" required="true"
        args="$(arg map)"/>

  <node pkg="quad_control" type="APPlanner2D" name="planner" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/planner.yaml"/>
  </node>

  <node pkg="quad_control" type="$(arg controller)" name="controller" output="screen">
    <rosparam command="load" file="$(find quad_control)/config/controller.yaml"/>
    <rosparam if="$(eval controller_params != '')" command="load" file="$(arg controller_params)"/>
    <param if="$(eval model_scale != '')" name="model_scale" type="double" value="$(arg model_scale)"/>
  </node>

  <node pkg="quad_control" type="Manager" name="manager" output="screen">
    <rosparam command="load" file="$(arg mission)"/>
  </node>

  <node pkg="quad_control" type="mission_monitor" name="mission_monitor" output="screen" required="true">
    <param name="exit_on_done" value="$(arg exit_on_done)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>

  <!-- The bag: odometry (NED; the ENU ground truth is the same state), wrench, the desired point as the stamped
       /hummingbird/reference (/plotTrajectory carries the same point without a stamp), the plan, the map,
       collisions, faults and the result; the odometry last (it subscribes in this order: see wait_for_nodes).
       bag_recorder is rosbag record reading in batches (see its docstring): rosbag
       record, woken for every message, made the mission about 15% slower (1.84x against 2.14x real time). -->
  <group if="$(eval record != '')">
    <node pkg="quad_control" type="bag_recorder" name="recorder" output="screen" required="true"
          args="-O $(arg record) /hummingbird/command/wrenchNED /hummingbird/reference /trajectory
                /planRequest /debugPath /debugPathPoints /map /hummingbird/collision /hummingbird/fault
                /hummingbird/controller_state /mission/result /tf_static /hummingbird/odometryNED"/>
  </group>

  <!-- RViz with the robot model (robot_state_publisher), the trail, waypoints, desired point and octomap. -->
  <include if="$(arg rviz)" file="$(find quad_control)/launch/rviz.launch">
    <arg name="world_name" value="$(arg world_name)"/>
  </include>
</launch>
