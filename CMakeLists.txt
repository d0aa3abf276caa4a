cmake_minimum_required(VERSION 3.0.2)
project(quad_control)

find_package(catkin REQUIRED COMPONENTS message_generation geometry_msgs nav_msgs std_msgs)

catkin_python_setup()

add_message_files(FILES UAVPose.msg PlanRequest.msg TrajectoryPoint.msg Trajectory.msg)
generate_messages(DEPENDENCIES geometry_msgs nav_msgs std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime geometry_msgs nav_msgs std_msgs)

# Every file in script/ without an extension is a node or tool; fixMap.py keeps its name (the report's).
file(GLOB QC_EXECUTABLES RELATIVE ${PROJECT_SOURCE_DIR} script/*)
list(FILTER QC_EXECUTABLES EXCLUDE REGEX "\\.(sh|md)$")
catkin_install_python(PROGRAMS ${QC_EXECUTABLES}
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
