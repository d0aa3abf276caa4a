"""The ROS nodes of the package, one class a module; each executable in ``script/`` is a few lines calling
:func:`quad_control.ros.node.main` with one of them. Topic names come from :mod:`quad_control.ros.topics`."""
