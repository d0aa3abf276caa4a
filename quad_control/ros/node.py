"""The one way an executable of the package runs its node: ``run_node(NAME, factory, description)``.

What every node needs and no node should write again:

- ``--help`` answers without a ROS master (roslaunch's ``__name:=``/``__log:=`` remappings are ignored);
- a fatal configuration or input error (:class:`NodeError`) is logged once as FATAL with its message and ends
  the process with exit status 1, without a traceback;
- a watchdog on the master and on the launcher: when the master disappears, or the roslaunch that started the
  node does (``kill -9`` of roslaunch leaves the master it started running: nothing would tell the nodes), the
  node shuts down within about ``MASTER_WATCHDOG_PERIOD * MASTER_WATCHDOG_MISSES`` seconds instead of living on
  as an orphan, and its ``shutdown()`` runs (a recorder closes its bag);
- the node's ``exit_status`` (an int attribute, 0 if absent) becomes the process's exit status.

A node object built by ``factory(options)`` may define ``spin()`` (default: ``rospy.spin()``), ``shutdown()`` (called
once, from rospy's shutdown hook) and ``exit_status``.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Callable

import rosgraph
import rospy

MASTER_WATCHDOG_PERIOD = 1.0  # s, wall
MASTER_WATCHDOG_MISSES = 3


class NodeError(Exception):
    """A fault that ends a node with one FATAL line (the message names the file, parameter or input)."""


def parse_cli(description: str, argv: list[str] | None = None,
              configure: Callable[[argparse.ArgumentParser], None] | None = None) -> argparse.Namespace:
    """Parse the command line after dropping ROS remappings; ``--help`` prints and exits before any master."""
    args = rospy.myargv(sys.argv if argv is None else argv)[1:]
    parser = argparse.ArgumentParser(description=description)
    if configure is not None:
        configure(parser)
    return parser.parse_args(args)


LAUNCHERS = (b'roslaunch', b'launch_checked', b'rostest')
"""Executables that start nodes as a launch (launch_checked: quad_control.ros.launch_status)."""


def launcher_pid(launchers: tuple[bytes, ...] = LAUNCHERS) -> int | None:
    """The pid of the launcher (one of ``launchers``) that started this process, None if something else did."""
    parent = os.getppid()
    try:
        with open(f'/proc/{parent}/cmdline', 'rb') as stream:
            words = stream.read().split(b'\0')
    except OSError:
        return None
    return parent if any(os.path.basename(w) in launchers for w in words[:2]) else None


def request_launch_shutdown() -> bool:
    """Ask the roslaunch that started this node to end the launch, as its Ctrl-C does (SIGINT): every node is
    stopped in order and nothing reports a died required process. False when no roslaunch started the node
    (rosrun; rostest, whose end its tests decide)."""
    pid = launcher_pid(LAUNCHERS[:2])
    if pid is None:
        return False
    os.kill(pid, signal.SIGINT)
    return True


def _watch_master(stop: threading.Event) -> None:
    master = rosgraph.Master(rospy.get_name())
    launcher = launcher_pid()
    misses = 0
    while not stop.wait(MASTER_WATCHDOG_PERIOD) and not rospy.is_shutdown():
        if launcher is not None and os.getppid() != launcher:
            rospy.logwarn('%s: the roslaunch that started this node is gone; shutting down', rospy.get_name())
            rospy.signal_shutdown('launcher gone')
            return
        if rosgraph.is_master_online(master_uri=master.master_uri):
            misses = 0
            continue
        misses += 1
        if misses >= MASTER_WATCHDOG_MISSES:
            rospy.logwarn('%s: the ROS master is gone; shutting down', rospy.get_name())
            rospy.signal_shutdown('ROS master gone')
            return


def run_node(name: str, factory: Callable[[argparse.Namespace], object], description: str,
             anonymous: bool = False, argv: list[str] | None = None,
             configure: Callable[[argparse.ArgumentParser], None] | None = None) -> int:
    """Initialise node ``name``, build it with ``factory(cli_options)`` and spin it; returns the exit status.

    ``configure`` adds the node's own command-line options to the parser (``--help`` lists them). Returns 1
    after logging a :class:`NodeError` raised while building or spinning.
    """
    options = parse_cli(description, argv, configure)
    try:
        rospy.init_node(name, anonymous=anonymous)
    except rospy.ROSInitException as err:  # the launch shut down while this node was starting
        sys.stderr.write(f'{name}: {err}\n')
        return 1
    stop = threading.Event()
    threading.Thread(target=_watch_master, args=(stop,), name='master-watchdog', daemon=True).start()
    node = None
    try:
        node = factory(options)
        shutdown = getattr(node, 'shutdown', None)
        if shutdown is not None:
            rospy.on_shutdown(shutdown)
        spin = getattr(node, 'spin', None)
        (spin or rospy.spin)()
    except NodeError as err:
        rospy.logfatal('%s: %s', rospy.get_name(), err)
        rospy.signal_shutdown(str(err))
        return 1
    finally:
        stop.set()
    return int(getattr(node, 'exit_status', 0) or 0)


def main(name: str, factory: Callable[[], object], description: str, **kwargs) -> None:
    """Entry point of an executable: ``sys.exit(run_node(...))``."""
    sys.exit(run_node(name, factory, description, **kwargs))
