"""``mission_spawn MISSION.yaml {position|yaw} [--spawn "x y z [yaw]"]``: the simulator's spawn pose for a mission.

Prints the value main.launch gives the simulator (``<param command=...>``): ``position`` the YAML list
[x, y, z] (world ENU, m, the bottom of the UAV) and ``yaw`` the ENU heading [rad]. Without ``--spawn`` (or with
an empty one, or ``mission``) both come from the mission's first waypoint (world NED,
:func:`~quad_control.planning.mission.spawn_of_mission`); ``--spawn`` overrides them (its yaw is optional: the
first waypoint's otherwise). A bad file or spawn: one line on stderr, exit status 1 (roslaunch then refuses the
launch, naming the command).
"""
from __future__ import annotations

import argparse
import sys

from quad_control.planning.mission import MissionError, load_mission, parse_spawn, spawn_of_mission

FROM_MISSION = ('', 'mission')
"""Values of ``--spawn`` (main.launch's ``spawn`` arg) that take the mission's first waypoint."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='mission_spawn', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('mission', help="the Manager's mission file (x<i>, y<i>, z<i>, yaw<i>; world NED)")
    parser.add_argument('what', choices=('position', 'yaw'))
    parser.add_argument('--spawn', default='',
                        help='"x y z [yaw]" world ENU [m, rad]; empty or mission: the first waypoint')
    options = parser.parse_args(argv)
    try:
        position, yaw = spawn_of_mission(load_mission(options.mission)[0])
        if options.spawn.strip() not in FROM_MISSION:
            position, given_yaw = parse_spawn(options.spawn)
            yaw = yaw if given_yaw is None else given_yaw
    except MissionError as err:
        sys.stderr.write(f'[FATAL] mission_spawn: {err}\n')
        return 1
    print(repr([float(v) for v in position]) if options.what == 'position' else repr(float(yaw)))
    return 0
