"""The build tools as a user runs them: buildOcto.launch and buildMap.launch end by themselves, and
build_octo / build_map exit 1 on bad input without writing anything (over a private ROS master)."""
import os
import shutil
import socket
import subprocess
import sys
import time

import pytest
from test_world_building_helpers import cylinder, map_errors, upright_shapes, write_world

from quad_control import PACKAGE_DIR
from quad_control.evaluation.runner import free_port
from quad_control.mapping.occupancy import load_map

pytestmark = pytest.mark.skipif(shutil.which('roslaunch') is None or shutil.which('rosmaster') is None,
                                reason='ROS tools not on PATH: run inside `source script/env.sh`')
SCRIPTS = os.path.join(PACKAGE_DIR, 'script')
SMALL_BOX = ['center_z:=1.0', 'size_x:=4', 'size_y:=4', 'size_z:=2']


@pytest.fixture(scope='module')
def ros_env(tmp_path_factory):
    """Environment of a private rosmaster started for these tests (other tests may run masters too)."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f'http://localhost:{port}',
               ROS_HOME=str(tmp_path_factory.mktemp('ros_home')))
    master = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        with socket.socket() as probe:
            if probe.connect_ex(('localhost', port)) == 0:
                break
        time.sleep(0.1)
    else:
        master.kill()
        pytest.fail('rosmaster did not start')
    yield env
    master.terminate()
    master.wait(timeout=10)


def run(command, env):
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=90)


def test_launch_files_build_octomap_then_map(ros_env, tmp_path):
    world = write_world(tmp_path / 'posts.world', [cylinder('p1', (0.6, -0.3, 1.0, 0, 0, 0), 0.3, 2.0),
                                                  cylinder('p2', (-1.0, 1.1, 0.5, 0, 0, 0), 0.2, 1.0)])
    octo, basename = tmp_path / 'octo' / 'posts.bt', tmp_path / 'maps' / 'posts'
    built = run(['roslaunch', 'quad_control', 'buildOcto.launch', f'world_name:={world}',
                 f'octo_file:={octo}', *SMALL_BOX], ros_env)
    assert octo.is_file(), built.stdout + built.stderr
    assert 'leaves occupied' in built.stdout and 'done in' in built.stdout  # progress is logged
    mapped = run(['roslaunch', 'quad_control', 'buildMap.launch', 'world_name:=posts', f'octo_file:={octo}',
                  f'map_file:={basename}', 'max_z:=1.9'], ros_env)
    assert os.path.isfile(f'{basename}.yaml'), mapped.stdout + mapped.stderr
    occupancy = load_map(f'{basename}.yaml')
    assert occupancy.data.shape == (41, 41) and occupancy.origin == (-2.0, -2.0, 0.0)  # the 4 m box's leaves
    invented, missing = map_errors(occupancy, upright_shapes(world, 0.1, 1.9))
    assert invented <= 0.1 and missing <= 0.1


def test_build_octo_refuses_an_unknown_world(ros_env, tmp_path):
    output = tmp_path / 'x.bt'
    result = run([sys.executable, os.path.join(SCRIPTS, 'build_octo'), '__name:=build_octo_bad_world',
                  '_world:=atlantis', f'_output:={output}'], ros_env)
    assert result.returncode == 1
    assert "unknown world 'atlantis'" in result.stdout + result.stderr and not output.exists()


def test_build_octo_refuses_an_inverted_box(ros_env, tmp_path):
    output = tmp_path / 'x.bt'
    result = run([sys.executable, os.path.join(SCRIPTS, 'build_octo'), '__name:=build_octo_bad_box',
                  '_size_z:=-5.0', f'_output:={output}'], ros_env)
    assert result.returncode == 1
    assert 'inverted' in result.stdout + result.stderr and not output.exists()


def test_build_map_refuses_an_unreadable_octree(ros_env, tmp_path):
    octo = tmp_path / 'bad.bt'
    octo.write_bytes(b'not an octree')
    result = run([sys.executable, os.path.join(SCRIPTS, 'build_map'), '__name:=build_map_bad_octree',
                  f'_octomap:={octo}', f'_output:={tmp_path / "m"}'], ros_env)
    assert result.returncode == 1
    assert 'is not an OctoMap binary tree' in result.stdout + result.stderr
    assert sorted(os.listdir(tmp_path)) == ['bad.bt']


def test_build_map_wants_both_origin_coordinates(ros_env, tmp_path):
    result = run([sys.executable, os.path.join(SCRIPTS, 'build_map'), '__name:=build_map_half_origin',
                  '_octomap:=' + os.path.join(PACKAGE_DIR, 'worlds', 'octo', 'arena.bt'), '_origin_x:=-5.0',
                  f'_output:={tmp_path / "m"}'], ros_env)
    assert result.returncode == 1 and 'origin_y' in result.stdout + result.stderr
    assert not os.listdir(tmp_path)
