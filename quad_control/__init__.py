"""quad_control: planning and control of a VTOL UAV (AscTec Hummingbird).

The algorithms live in plain numpy modules (no rospy) in the sub-packages; the ROS nodes in ``script/`` are thin
adapters around them.
"""
import os
from pkgutil import extend_path

# The generated messages (quad_control.msg) live in the catkin devel/install space: let a source checkout that
# comes first on sys.path still find them.
__path__ = extend_path(__path__, __name__)



def _package_dir():
    # Imported through catkin's devel space, __file__ is the generated shim: pick the path entry that sits in
    # the package itself (next to package.xml).
    for entry in __path__:
        root = os.path.dirname(os.path.abspath(entry))
        if os.path.isfile(os.path.join(root, 'package.xml')):
            return root
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


PACKAGE_DIR = _package_dir()
"""Root of the catkin package (holds config/, worlds/, launch/)."""
