"""ROS adapters shared by the nodes: message conversion and parameter reading (these modules import rospy)."""
