cmake_minimum_required(VERSION 3.0.2)
project(quad_control)

find_package(catkin REQUIRED COMPONENTS message_generation geometry_msgs nav_msgs std_msgs)

catkin_python_setup()

add_message_files(FILES UAVPose.msg PlanRequest.msg TrajectoryPoint.msg Trajectory.msg)
generate_messages(DEPENDENCIES geometry_msgs nav_msgs std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime geometry_msgs nav_msgs std_msgs)

# The nodes (docs/ROS_API.md, Nodes: no .py suffix except the report's fixMap.py) and the tools.
catkin_install_python(PROGRAMS
  script/APPlanner2D script/APPlanner3D script/Controller script/PController script/Manager script/Simulator
  script/map_server script/map_saver script/fixMap.py
  script/build_octo script/build_map script/plan_mission
  script/mission_monitor script/bag_recorder script/evaluate_mission script/plot_mission script/launch_checked
  script/mission_visualizer script/mission_spawn script/OctoMapper script/Explorer script/flight_video script/campaign
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config worlds
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB QC_ROSTESTS RELATIVE ${PROJECT_SOURCE_DIR} test/rostest/*.test)
  foreach(T ${QC_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
