"""Installs the quad_control Python library (catkin_python_setup)."""
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=[
        'quad_control',
        'quad_control.planning',
        'quad_control.control',
        'quad_control.sim',
        'quad_control.mapping',
        'quad_control.ros',
        'quad_control.ros.wire',
        'quad_control.nodes',
        'quad_control.evaluation',
    ],
))
