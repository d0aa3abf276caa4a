"""map_server refuses a missing or malformed map file, naming the file and the field, with exit status 1."""
import os
import subprocess
import sys

import pytest

pytest.importorskip('rospy')
SCRIPT = os.path.join(os.path.dirname(__file__), '..', '..', 'script', 'map_server')


def run(path):
    env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:1')  # no master: must fail before needing one
    return subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True, timeout=30, env=env)


def test_missing_file(tmp_path):
    done = run(str(tmp_path / 'absent.yaml'))
    assert done.returncode == 1
    assert 'absent.yaml' in done.stderr and 'cannot read' in done.stderr


def test_malformed_field(tmp_path):
    (tmp_path / 'bad.yaml').write_text('image: bad.pgm\nresolution: -0.1\norigin: [0, 0, 0]\nnegate: 0\n'
                                       'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    done = run(str(tmp_path / 'bad.yaml'))
    assert done.returncode == 1
    assert 'bad.yaml' in done.stderr and 'resolution' in done.stderr


def test_missing_image(tmp_path):
    (tmp_path / 'noimg.yaml').write_text('image: nowhere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n'
                                         'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    done = run(str(tmp_path / 'noimg.yaml'))
    assert done.returncode == 1 and 'nowhere.pgm' in done.stderr


def test_a_huge_image_is_one_fatal_line_not_a_memory_error(tmp_path):
    (tmp_path / 'huge.pgm').write_bytes(b'P5\n20000 20000\n255\n' + bytes(1024))
    (tmp_path / 'huge.yaml').write_text('image: huge.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n'
                                        'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    done = run(str(tmp_path / 'huge.yaml'))
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('[FATAL] map_server:'), done.stderr
    assert 'huge.pgm' in lines[0] and 'max_cells' in lines[0] and 'MemoryError' not in done.stderr


def test_help_needs_no_master():
    done = subprocess.run([sys.executable, SCRIPT, '--help'], capture_output=True, text=True, timeout=30,
                          env=dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:1'))
    assert done.returncode == 0 and '--max-cells' in done.stdout
