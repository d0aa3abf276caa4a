"""fixMap.py (issue 6, step 3): relative image path, origin yaw 0, idempotent, errors leave the file alone."""
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from quad_control import PACKAGE_DIR
from quad_control.mapping.fixmap import fix_map, map_yaml_path
from quad_control.mapping.occupancy import MapFormatError, OccupancyMap, load_map, save_map

SCRIPT = os.path.join(PACKAGE_DIR, 'script', 'fixMap.py')
SAVER_STYLE = """image: {image}
resolution: 0.100000
origin: [-10.000000, -10.000000, {third}]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

"""


@pytest.fixture
def saved(tmp_path):
    """A 4 x 3 map written by the map saver, its YAML then rewritten as map_saver lays it out."""
    data = np.zeros((3, 4), dtype=np.int8)
    data[1, 2] = 100
    path = save_map(OccupancyMap(data, 0.1, (-10.0, -10.0, 0.0)), str(tmp_path / 'w'))
    return tmp_path, path, data


def test_absolute_image_and_origin_yaw_are_normalised_then_nothing_changes(saved):
    folder, path, data = saved
    with open(path, 'w') as stream:
        stream.write(SAVER_STYLE.format(image=folder / 'w.pgm', third='0.523599'))
    assert fix_map(path) is True
    meta = yaml.safe_load(open(path))
    assert meta['image'] == 'w.pgm' and meta['origin'] == [-10.0, -10.0, 0.0]
    assert meta['negate'] == 0 and meta['free_thresh'] == 0.196  # other fields kept
    np.testing.assert_array_equal(load_map(path).data, data)
    text, mtime = open(path).read(), os.stat(path).st_mtime_ns
    assert fix_map(path) is False
    assert open(path).read() == text and os.stat(path).st_mtime_ns == mtime


def test_map_moved_with_its_image_is_repaired(saved):
    folder, path, _ = saved
    with open(path, 'w') as stream:
        stream.write(SAVER_STYLE.format(image='/elsewhere/maps/w.pgm', third='nan'))
    assert fix_map(path) is True
    assert yaml.safe_load(open(path))['image'] == 'w.pgm'


def test_map_of_the_saver_is_already_normal(saved):
    _, path, _ = saved
    text = open(path).read()
    assert fix_map(path) is False and open(path).read() == text


@pytest.mark.parametrize('content, message', [
    ('image: nowhere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n', 'names no file'),
    ('image: w.pgm\nresolution: 0.1\n', "missing field 'origin'"),
    ('image: w.pgm\nresolution: 0.1\norigin: [a, 0, 0]\n', 'numbers'),
    ('image: w.pgm\nresolution: 0.1\norigin: [.nan, 0, 0]\n', 'finite'),
    ('- a list\n', 'mapping'), ('image: [unclosed\n', 'not valid YAML')])
def test_malformed_yaml_is_refused_and_left_untouched(saved, content, message):
    _, path, _ = saved
    with open(path, 'w') as stream:
        stream.write(content)
    with pytest.raises(MapFormatError, match=message):
        fix_map(path)
    assert open(path).read() == content


def test_world_name_selects_the_maps_folder():
    assert map_yaml_path('arena') == os.path.join(PACKAGE_DIR, 'worlds', 'maps', 'arena.yaml')
    assert map_yaml_path('/tmp/x/m.yaml') == '/tmp/x/m.yaml'


def test_script_runs_twice_and_reports_errors(saved):
    folder, path, _ = saved
    with open(path, 'w') as stream:
        stream.write(SAVER_STYLE.format(image=folder / 'w.pgm', third='1.0'))
    first = subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True, timeout=30)
    text = open(path).read()
    second = subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True, timeout=30)
    assert first.returncode == 0 and second.returncode == 0, first.stderr + second.stderr
    assert 'already normalised' in second.stdout and open(path).read() == text
    missing = subprocess.run([sys.executable, SCRIPT, str(folder / 'none.yaml')], capture_output=True,
                             text=True, timeout=30)
    assert missing.returncode == 1 and 'cannot read map file' in missing.stderr
