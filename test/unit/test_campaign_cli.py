"""The campaign tool: --help without a master, a bad spec or argument exits 2 with one line naming it."""
import os
import subprocess
import sys

from quad_control import PACKAGE_DIR
from quad_control.campaign.cli import main

SCRIPT = os.path.join(PACKAGE_DIR, 'script', 'campaign')


def test_help_answers_without_a_master():
    env = {**os.environ, 'ROS_MASTER_URI': 'http://127.0.0.1:1'}
    done = subprocess.run([sys.executable, SCRIPT, '--help'], capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 0 and '--scheduler' in done.stdout and 'flights.parquet' in done.stdout


def test_a_bad_spec_or_argument_exits_2(tmp_path, capsys):
    assert main([str(tmp_path / 'missing.yaml')]) == 2
    assert 'missing.yaml' in capsys.readouterr().err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('flights: 2\nwind: {speed: [3, 1]}\n')
    assert main([str(bad)]) == 2
    assert 'wind.speed' in capsys.readouterr().err
    smoke = os.path.join(PACKAGE_DIR, 'config', 'campaigns', 'smoke.yaml')
    assert main([smoke, '--flights', '0', '--out', str(tmp_path / 'out')]) == 2
    assert '--flights must be >= 1' in capsys.readouterr().err
