"""Every executable in script/ answers --help without a ROS master (ROS_MASTER_URI on a closed port): exit 0,
a usage text, within a bound. env.sh is the exception: it is sourced, not run."""
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

pytest.importorskip('rospy')
SCRIPTS = os.path.join(os.path.dirname(__file__), '..', '..', 'script')
SOURCED = {'env.sh'}
TIMEOUT = 60.0
"""Wall seconds per script: 2-9 s measured on the shared 2-core machine under load (rospy and numpy imports)."""


def executables() -> list[str]:
    names = sorted(n for n in os.listdir(SCRIPTS) if n not in SOURCED and not n.startswith('.'))
    assert len(names) >= 20, names  # the 20 tools and nodes of the package
    return names


def ask_help(name: str) -> subprocess.CompletedProcess:
    path = os.path.join(SCRIPTS, name)
    with open(path) as stream:
        shebang = stream.readline()
    command = [sys.executable, path] if 'python' in shebang else ['bash', path]
    env = dict(os.environ, ROS_MASTER_URI='http://127.0.0.1:1')  # nothing listens there
    return subprocess.run([*command, '--help'], capture_output=True, text=True, timeout=TIMEOUT, env=env,
                          stdin=subprocess.DEVNULL)


def test_every_executable_answers_help_without_a_master():
    names = executables()
    with ThreadPoolExecutor(max_workers=4) as pool:
        done = dict(zip(names, pool.map(ask_help, names), strict=True))
    failed = {n: (d.returncode, d.stderr[-300:]) for n, d in done.items() if d.returncode != 0}
    assert not failed, failed
    silent = [n for n, d in done.items() if 'usage' not in (d.stdout + d.stderr).lower()]
    assert not silent, f'no usage text from {silent}'
