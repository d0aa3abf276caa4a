<?xml version="1.0"?>
<!-- The report's whole mission (section 3.5), or a mission of your own: the PyBullet simulator on a world with the
     UAV spawned at the mission's first waypoint, the map server (the world's map, built and cached when the world
     has none yet), APPlanner2D, PController (or Controller) with its model 10% under the truth, the Manager with
     the mission's waypoints (then goals from RViz's "2D Nav Goal" or /mission/goal), the mission monitor, and a
     1 N wind along world x. roslaunch with its ros-args option lists every arg with its doc.
     roslaunch quad_control main.launch [world_name:=arena|/path/to/my.world] [mission:=/path/to/mission.yaml]
       [controller:=PController|Controller|none] [gui:=false] [rviz:=false] [record:=/path/to/bag] [rtf:=1.0]
       [exit_on_done:=false] [output_dir:=none] [wind:=true] [wind_x:=N wind_y:=N wind_z:=N] [spawn:="x y z [yaw]"]
       [map:=auto] [planner_params:=FILE] [controller_params:=FILE] [model_scale:=0.9] [clock_rate:=100]
       [video:=/path/to/flight.mp4]
     The simulator, the map server, the Manager, the mission monitor and the recorder are required: if one of them
     ends (a bad world, map or mission file, a waypoint in an obstacle, a bag path that cannot be written), the
     launch ends with it. With exit_on_done the monitor ends the launch when the UAV is at rest after motors off;
     `rosrun quad_control launch_checked quad_control main.launch ...` (script/run_mission.sh does) exits non-zero
     when the mission is not completed or a required node failed, which roslaunch itself never does.  -->
<launch>
  <arg name="world_name" default="arena"
       doc="the world: a name in worlds/ (worlds/NAME.world) or a path to an SDF file"/>
  <arg name="map" default="auto"
       doc="map_server YAML of the world; auto: worlds/maps/NAME.yaml, or for a world without one the map the world-building pipeline builds once (cached by the world file's SHA-256 under $ROS_HOME/quad_control/maps)"/>
  <arg name="mission" default="$(find quad_control)/config/mission.yaml"
       doc="the Manager's mission file (x&lt;i&gt;, y&lt;i&gt;, z&lt;i&gt;, yaw&lt;i&gt;, steadyTime&lt;i&gt;; world NED): it replaces the waypoints, nothing is merged"/>
  <arg name="spawn" default="mission"
       doc="spawn pose 'x y z [yaw]' (world ENU, m, rad; the bottom of the UAV); mission: the mission's first waypoint"/>
  <arg name="controller" default="PController"
       doc="PController, Controller, or none (no controller: the UAV stays with its motors off, e.g. to watch the wind)"/>
  <arg name="gui" default="false" doc="PyBullet GUI (needs a display)"/>
  <arg name="rviz" default="false" doc="RViz with config/mission.rviz (apt-get install rviz)"/>
  <arg name="record" default="none" doc="bag path; none (or empty): no recording"/>
  <arg name="rtf" default="1.0" doc="real-time factor: 1 = wall clock, 0 = as fast as possible"/>
  <arg name="exit_on_done" default="false" doc="end the launch once landed, motors off, at rest and evaluated"/>
  <arg name="output_dir" default="none" doc="folder of the monitor's evaluation.json; none (or empty): not written"/>
  <arg name="wind" default="true" doc="apply the wind (config/wind.yaml: 1 N along world x)"/>
  <arg name="wind_x" default="config" doc="wind force along world ENU x [N]; config: config/wind.yaml's"/>
  <arg name="wind_y" default="config" doc="wind force along world ENU y [N]; config: config/wind.yaml's"/>
  <arg name="wind_z" default="config" doc="wind force along world ENU z (up) [N]; config: config/wind.yaml's"/>
  <arg name="planner_params" default="none"
       doc="YAML of planner parameters loaded over config/planner.yaml (table 2.1 names); none: only that file"/>
  <arg name="controller_params" default="none"
       doc="YAML of controller parameters loaded over config/controller.yaml (table 3.1 names); none: only that file"/>
  <arg name="model_scale" default="config"
       doc="the controller's model = the true mass and inertia x this; config: config/controller.yaml's (0.9)"/>
  <arg name="clock_rate" default="100" doc="/clock rate [Hz simulated]; the nodes take their per-step time from stamps"/>
  <arg name="planner" default="APPlanner2D"
       doc="APPlanner2D (config/planner.yaml, on the map) or APPlanner3D (config/planner3d.yaml, on worlds/octo/WORLD.bt)"/>
  <arg if="$(eval planner not in ('APPlanner2D', 'APPlanner3D'))" name="_check_planner"
       value="$(eval arg('planner:=' + planner + ' is unknown (APPlanner2D or APPlanner3D)'))"/>
  <arg name="video" default="none"
       doc="MP4 path of a chase-camera video of the flight (flight_video), rendered in the background when the launch ends; none (or empty): no video"/>
  <!-- An unknown controller type fails here, in one line, instead of a simulator waiting for its answers. -->
  <arg if="$(eval controller not in ('PController', 'Controller', 'none'))" name="_check_controller"
       value="$(eval arg('controller:=' + controller + ' is unknown (PController, Controller or none)'))"/>

  <param name="/use_sim_time" value="true"/>

  <!-- Wind of table 1.1: global parameters, as the original WindPlugin read them. -->
  <rosparam command="load" file="$(find quad_control)/config/wind.yaml"/>
  <param name="wind/enabled" value="$(arg wind)"/>
  <param if="$(eval wind_x not in ('', 'config'))" name="wind/fx" type="double" value="$(arg wind_x)"/>
  <param if="$(eval wind_y not in ('', 'config'))" name="wind/fy" type="double" value="$(arg wind_y)"/>
  <param if="$(eval wind_z not in ('', 'config'))" name="wind/fz" type="double" value="$(arg wind_z)"/>

  <node pkg="quad_control" type="Simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find quad_control)/config/simulator.yaml"/>
    <param name="world" value="$(arg world_name)"/>
    <!-- The mission's first waypoint (or the spawn arg), converted to ENU by script/mission_spawn, which also
         refuses a bad mission file or spawn before anything starts. -->
    <param name="spawn" type="yaml"
           command="rosrun quad_control mission_spawn $(arg mission) position --spawn '$(arg spawn)'"/>
    <param name="spawn_yaw" type="double"
           command="rosrun quad_control mission_spawn $(arg mission) yaw --spawn '$(arg spawn)'"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="rtf" value="$(arg rtf)"/>
    <!-- Start the clock only once the controller answers: every run then flies from the same state. -->
    <param name="wait_for_controller" value="$(eval controller != 'none')"/>
    <!-- ...and only once the observers receive all their topics: a monitor or a recorder that connects late
         (a loaded machine, a slow import) would miss the flight's first messages. -->
    <rosparam param="wait_for_nodes" if="$(eval record in ('', 'none'))">[mission_monitor]</rosparam>
    <rosparam param="wait_for_nodes" unless="$(eval record in ('', 'none'))">[mission_monitor, recorder]</rosparam>
    <rosparam param="wait_for_nodes" if="$(eval video not in ('', 'none'))" subst_value="true">$(eval str(['mission_monitor', 'flight_video'] + (['recorder'] if record not in ('', 'none') else [])))</rosparam>
    <!-- Every node of this graph takes its per-step time from message stamps: a 100 Hz /clock spares each
         step the writes to, and the wake-up of, every /clock subscriber (rosout among them). -->
    <param name="clock_rate" value="$(arg clock_rate)"/>
  </node>

  <!-- Every node but the simulator and the controller reads /clock and its 1 kHz streams in batches
       (quad_control.ros.wire): a subscriber woken for each message makes every write of the lockstep loop
       slower (bench/README.md, Lockstep costs). The controller's time is the stamp of the odometry it answers. -->
  <node pkg="quad_control" type="map_server" name="map_server" output="screen" required="true">
    <param name="world" value="$(arg world_name)"/>
    <param if="$(eval map not in ('', 'auto'))" name="map_file" value="$(arg map)"/>
  </node>

  <node pkg="quad_control" type="$(arg planner)" name="planner" output="screen">
    <rosparam if="$(eval planner == 'APPlanner2D')" command="load" file="$(find quad_control)/config/planner.yaml"/>
    <rosparam if="$(eval planner == 'APPlanner3D')" command="load"
              file="$(find quad_control)/config/planner3d.yaml"/>
    <param if="$(eval planner == 'APPlanner3D')" name="world" value="$(arg world_name)"/>
    <rosparam if="$(eval planner_params not in ('', 'none'))" command="load" file="$(arg planner_params)"/>
  </node>

  <node if="$(eval controller != 'none')" pkg="quad_control" type="$(arg controller)" name="controller"
        output="screen">
    <rosparam command="load" file="$(find quad_control)/config/controller.yaml"/>
    <rosparam if="$(eval controller_params not in ('', 'none'))" command="load" file="$(arg controller_params)"/>
    <param if="$(eval model_scale not in ('', 'config'))" name="model_scale" type="double" value="$(arg model_scale)"/>
  </node>

  <!-- The Manager reads the mission file itself (~mission_file): loading it as parameters would merge it with
       what the parameter server already holds (a 3-waypoint file over a 4-waypoint mission keeps the 4th).
       It checks the waypoints against the map with the planner's parameters (/planner) before sending them. -->
  <node pkg="quad_control" type="Manager" name="manager" output="screen" required="true" clear_params="true">
    <param name="mission_file" value="$(arg mission)"/>
  </node>

  <node pkg="quad_control" type="mission_monitor" name="mission_monitor" output="screen" required="true">
    <param name="exit_on_done" value="$(arg exit_on_done)"/>
    <param name="output_dir" value="$(eval '' if output_dir == 'none' else output_dir)"/>
    <!-- The progress line's real-time check: a warning when the asked rtf is not held. -->
    <param name="rtf" type="double" value="$(arg rtf)"/>
  </node>

  <!-- The bag: odometry (NED; the ENU ground truth is the same state), wrench, the desired point as the stamped
       /hummingbird/reference (/plotTrajectory carries the same point without a stamp), the plan, the map,
       collisions, faults, the result and the goals' outcomes; the odometry last (it subscribes in this order: see
       wait_for_nodes). bag_recorder is rosbag record reading in batches (see its docstring): rosbag record, woken
       for every message, slows the whole mission down (bench/README.md, bench_mission.py). -->
  <group unless="$(eval record in ('', 'none'))">
    <node pkg="quad_control" type="bag_recorder" name="recorder" output="screen" required="true"
          args="-O $(arg record) /hummingbird/command/wrenchNED /hummingbird/reference /trajectory
                /planRequest /debugPath /debugPathPoints /map /hummingbird/collision /hummingbird/fault
                /hummingbird/controller_state /mission/result /mission/goal_status /tf_static
                /hummingbird/odometryNED"/>
  </group>

  <!-- The video keeps 30 poses per simulated second of the odometry and renders them after the launch, in
       the background (its log: PATH.log); plot_mission renders the same video from a bag. -->
  <node if="$(eval video not in ('', 'none'))" pkg="quad_control" type="flight_video" name="flight_video" output="screen">
    <param name="path" value="$(arg video)"/>
    <param name="world" value="$(arg world_name)"/>
  </node>

  <!-- RViz with the robot model (robot_state_publisher), the trail, waypoints, desired point and octomap. -->
  <include if="$(arg rviz)" file="$(find quad_control)/launch/rviz.launch">
    <arg name="world_name" value="$(arg world_name)"/>
    <arg name="config" value="$(eval find('quad_control') + '/config/' + ('mission3d' if planner == 'APPlanner3D' else 'mission') + '.rviz')"/>
  </include>
</launch>
