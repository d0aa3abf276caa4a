<?xml version="1.0"?>
<package format="3">
  <name>quad_control</name>
  <version>0.1.0</version>
  <description>
    Motion planning (artificial potentials with a navigation-function escape from local minima) and
    passivity-based control with an external-wrench estimator for a VTOL UAV (AscTec Hummingbird),
    with a PyBullet simulator node in place of Gazebo/RotorS.
  </description>
  <maintainer email="dev@quad-control.invalid">quad_control developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>std_msgs</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-catkin-pkg</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- PyBullet (the simulator, the world-building pipeline): rosdep's pip key (rosdistro rosdep/python.yaml).
       octomap-python (the .bt files) has no rosdep key: requirements.txt pins it with PyBullet, and README,
       "Build it in your own catkin workspace", installs both with pip. -->
  <exec_depend>python3-pybullet-pip</exec_depend>
  <!-- Campaigns (rosrun quad_control campaign): pip packages pinned in requirements.txt (dask==2026.8.0,
       distributed==2026.8.0, pyarrow==22.0.0), which script/env.sh installs into the venv; no rosdep keys. -->
  <export>
    <pip_requirements>requirements.txt: dask distributed pyarrow</pip_requirements>
  </export>

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
