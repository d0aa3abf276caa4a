"""roslaunch with an exit status: the first non-zero exit status of a required node, 0 otherwise.

roslaunch 1.15 (Debian's) ends with status 0 whatever its nodes did: its ``main()`` returns after the process
monitor has stopped, and a required node that dies only prints the "REQUIRED process has died" banner before
the shutdown (roslaunch/__init__.py, roslaunch/pmon.py; ros/ros_comm issue 919, unmerged pull request 2082).
This runs the same ``roslaunch.main`` in this process with one process listener added to its parent, so a
script sees a failed mission (the monitor's exit status 3 with exit_on_done) or a required node that failed
(exit status 1 of a map_server refusing its map, of a recorder that cannot write) in ``$?``. A node stopped by
the launch's own shutdown (Ctrl-C, the monitor's request when the mission is completed) is not a failure.
Errors of roslaunch itself (an unknown controller type: RLException) keep roslaunch's status 1.
"""
from __future__ import annotations

import sys

import roslaunch
import roslaunch.parent
from roslaunch.pmon import ProcessListener


class RequiredStatus(ProcessListener):
    """Keeps the exit status of the first required process that ended with a non-zero one."""

    def __init__(self):
        self.parent = None
        self.status = 0
        self.process = None

    def process_died(self, process_name, exit_code):
        if self.status or not exit_code:
            return
        runner = getattr(self.parent, 'runner', None)
        process = runner.pm.get_process(process_name) if runner is not None and runner.pm is not None else None
        if process is not None and process.required:
            # A signal's negative code becomes the shell's 128 + signal number.
            self.status = exit_code if exit_code > 0 else 128 - exit_code
            self.process = process_name


def main(argv: list[str] | None = None) -> int:
    """``launch_checked [roslaunch options] PACKAGE FILE.launch [arg:=value ...]``; returns the exit status."""
    listener = RequiredStatus()
    base = roslaunch.parent.ROSLaunchParent

    class Parent(base):
        def __init__(self, *args, **kwargs):
            kwargs['process_listeners'] = [*(kwargs.get('process_listeners') or ()), listener]
            super().__init__(*args, **kwargs)
            listener.parent = self

    roslaunch.parent.ROSLaunchParent = Parent
    try:
        roslaunch.main(['roslaunch', *(sys.argv[1:] if argv is None else argv)])
    finally:
        roslaunch.parent.ROSLaunchParent = base
    if listener.status:
        print(f'[launch_checked] required process {listener.process} failed: exit status {listener.status}',
              file=sys.stderr)
    return listener.status
