"""The nodes refuse a mistyped parameter at start: one FATAL line naming it and the closest valid name, exit 1
(APPlanner2D's ``/planner/kR``, PController's ``~kpp``, Controller's ``~hierarchical/kpdd``, a Simulator's
``/wind/fxx``, build_octo's ``~leafsize``), over a private ROS master."""
import os
import shutil
import subprocess
import sys

import pytest
import test_world_building_tools

from quad_control import PACKAGE_DIR

pytestmark = pytest.mark.skipif(shutil.which('rosmaster') is None or shutil.which('rosparam') is None,
                                reason='ROS tools not on PATH: run inside `source script/env.sh`')
SCRIPTS = os.path.join(PACKAGE_DIR, 'script')
CONFIG = os.path.join(PACKAGE_DIR, 'config')
ros_env = test_world_building_tools.ros_env  # the private rosmaster of the world-building tools' tests


def start_node(env, script, name, yaml_file=None, namespace=None, *args):
    """Load ``yaml_file`` under ``namespace`` (default the node's), run the node; returns (exit status, output)."""
    if yaml_file:
        subprocess.run(['rosparam', 'load', os.path.join(CONFIG, yaml_file), namespace or f'/{name}'], env=env,
                       check=True, timeout=30)
    run = subprocess.run([sys.executable, os.path.join(SCRIPTS, script), f'__name:={name}', *args], env=env,
                         capture_output=True, text=True, timeout=60)
    return run.returncode, run.stdout + run.stderr


def test_planner_refuses_kR(ros_env):
    status, output = start_node(ros_env, 'APPlanner2D', 'planner', 'planner.yaml', None, '_kR:=3.0')
    assert status == 1, output
    assert 'unknown parameter ~kR; did you mean ~kr?' in output and 'Traceback' not in output


def test_pcontroller_refuses_kpp(ros_env):
    status, output = start_node(ros_env, 'PController', 'pcontroller', 'controller.yaml', None, '_kpp:=1.0')
    assert status == 1, output
    assert 'unknown parameter ~kpp; did you mean ~kp?' in output and 'Traceback' not in output


def test_controller_refuses_hierarchical_kpdd(ros_env):
    status, output = start_node(ros_env, 'Controller', 'hcontroller', 'controller.yaml', None,
                                '_hierarchical/kpdd:=1.0')
    assert status == 1, output
    assert 'unknown parameter ~hierarchical/kpdd; did you mean ~hierarchical/kpd?' in output
    assert 'Traceback' not in output


def test_simulator_refuses_a_wind_typo(ros_env):
    subprocess.run(['rosparam', 'set', '/wind/fxx', '1.0'], env=ros_env, check=True, timeout=30)
    try:
        status, output = start_node(ros_env, 'Simulator', 'simulator', 'simulator.yaml')
    finally:
        subprocess.run(['rosparam', 'delete', '/wind/fxx'], env=ros_env, check=True, timeout=30)
    assert status == 1, output
    assert 'unknown parameter /wind/fxx; did you mean /wind/fx?' in output and 'Traceback' not in output


def test_build_octo_refuses_a_typo_and_writes_nothing(ros_env, tmp_path):
    output = tmp_path / 'x.bt'
    status, output_text = start_node(ros_env, 'build_octo', 'build_octo_typo', None, None, '_leafsize:=0.2',
                                     f'_output:={output}')
    assert status == 1, output_text
    assert 'unknown parameter ~leafsize; did you mean ~leaf_size?' in output_text and not output.exists()
