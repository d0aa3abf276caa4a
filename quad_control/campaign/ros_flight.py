"""One campaign flight through the full ROS graph: main.launch on a private master
(:func:`quad_control.evaluation.runner.launch_mission`) with the flight's launch args, recorded; the row holds
the mission monitor's own evaluation (evaluation.json) and the path read back from the bag. Used by
``campaign --ros`` so that a user can check that the graph and the in-process flights agree.
"""
from __future__ import annotations

import os
import time
import traceback
from typing import Any

from quad_control.campaign.flight import RESULT_COLUMNS, _row_params, fill_results, launch_args, replay_command
from quad_control.campaign.preflight import preflight
from quad_control.campaign.spec import FlightParams


def fly_ros(params: FlightParams, folder: str) -> tuple[dict | None, str, str, str, Any, str, dict]:
    """(monitor's result or None, world, map YAML, bag path, MissionRun, mission file, the preflight's row
    columns) of the flight through main.launch."""
    from quad_control.evaluation.runner import launch_mission
    pre = preflight(params, folder)
    run_folder = os.path.join(folder, 'ros', f'flight-{params.flight:05d}')
    args = launch_args(params, pre.world, pre.map_yaml, os.path.join(folder, 'replay'), pre.mission)
    run = launch_mission(run_folder, *args, timeout=params.time_limit)
    return run.result, pre.world, pre.map_yaml, run.bag, run, pre.mission, pre.columns()


def run_flight_ros(params: FlightParams, folder: str) -> dict:
    """One row, flown through main.launch (see the module docstring); a failure is a failed row."""
    row = {**_row_params(params), **RESULT_COLUMNS}
    start = time.monotonic()
    try:
        result, world, map_yaml, bag, run, mission, columns = fly_ros(params, folder)
        row.update(world_file=world, map_file=map_yaml, **columns,
                   replay=replay_command(params, world, map_yaml, os.path.join(folder, 'replay'), mission))
        if result is None or 'max_position_error' not in result:
            tail = run.log_text()[-400:].replace('\n', ' | ')
            reasons = '; '.join(result.get('reasons', [])) if result else f'no evaluation (exit {run.status})'
            row.update(error=f'ros: {reasons}: {tail}', reasons=reasons, wall_s=time.monotonic() - start)
            return row
        from quad_control.ros.bag_log import read_bag
        log, _ = read_bag(bag)
        fill_results(row, result, log.odom_position[:, 1], log.odom_position[:, 0])
        # The planner's status is on /planStatus, which main.launch does not record.
        row.update(plan_reason='not recorded by main.launch', wall_s=time.monotonic() - start)
    except Exception as err:  # a failed flight is a row: the campaign goes on
        last = traceback.extract_tb(err.__traceback__)[-1]
        row.update(error=f'{type(err).__name__}: {err} ({os.path.basename(last.filename)}:{last.lineno})',
                   reasons=f'exception: {type(err).__name__}: {err}', wall_s=time.monotonic() - start)
    return row
