"""quad_control: planning and control of a VTOL UAV (AscTec Hummingbird).

The algorithms live in plain numpy modules (no rospy) in the sub-packages; the ROS nodes in ``script/`` are thin
adapters around them.
"""
import os
from pkgutil import extend_path

# The generated messages (quad_control.msg) live in the catkin devel/install space: let a source checkout that
# comes first on sys.path still find them.
__path__ = extend_path(__path__, __name__)

PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
"""Root of the catkin package (holds config/, worlds/, launch/)."""
