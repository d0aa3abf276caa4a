#!/usr/bin/env python3
"""Benchmark of the controllers: time of one control step, and closed-loop figures with the simulator core.

    python3 bench/bench_controller.py [--steps 20000] [--figures] [--mission]

Timing: states recorded from a closed-loop flight (take-off, move with a yaw turn) are replayed through
``compute()`` of Controller and PController (the node's core work per odometry message), and through the
node's per-message path (serialized odometry decoded, the ControlTick: flight phase and compute). Prints
mean, median (robust to a loaded machine's preemptions) and 99th percentile [us]; the target is <= 100 us mean
(10% of the 1 ms period).
``--figures``: hover with the mission's model error and wind (steady error, force estimate), the same
without estimator against the analytic prediction, a 1 m step (overshoot, settling).
``--mission``: the planned mission (config/*.yaml) flown in-process; max tracking error outside the take-off.
"""
import argparse
import os
import sys
import time

import numpy as np
import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..'))
sys.path.insert(0, ROOT)

from quad_control.control.closed_loop import fly  # noqa: E402
from quad_control.control.config import controller_model, mission_config  # noqa: E402
from quad_control.control.flight import FlightManager, Phase  # noqa: E402
from quad_control.control.hierarchical import Controller  # noqa: E402
from quad_control.control.passivity import PController  # noqa: E402
from quad_control.control.reference import Reference  # noqa: E402
from quad_control.control.tick import ControlTick  # noqa: E402
from quad_control.control.waypoints import waypoint_trajectory  # noqa: E402
from quad_control.vehicle import GRAVITY, load_vehicle  # noqa: E402

WIND_ENU = (1.0, 0.0, 0.0)
KINDS = {'Controller': (Controller, 'hierarchical'), 'PController': (PController, 'passivity')}


def simulator(truth, **kw):
    from quad_control.sim.simulator import QuadSimulator
    return QuadSimulator(truth, wind_enu=WIND_ENU, **kw)


def demo_trajectory(start):
    x, y, z, yaw = (*start.position, start.euler[2])
    poses = [(x, y, z, yaw), (x, y, -1.0, yaw), (x + 1.5, y + 0.5, -1.0, 0.0), (x + 1.5, y + 0.5, -0.05, 0.0)]
    return waypoint_trajectory(poses, steady_times=[0.5, 1.0, 0.5, 0.5])


def record_states(truth, seconds=20.0):
    """(state, reference, grounded) of every step of a closed-loop flight with PController."""
    cfg = mission_config('passivity')
    sim = simulator(truth, world='arena')
    try:
        flight, ctrl = FlightManager(cfg), PController(cfg, controller_model(cfg, vehicle=truth))
        flight.set_trajectory(demo_trajectory(sim.state()))
        samples = []
        for _ in range(int(seconds / sim.dt)):
            state = sim.state()
            ref = flight.step(state, sim.time)
            if ref is None:
                sim.step(0.0, np.zeros(3))
                continue
            samples.append((state, ref.copy(), flight.grounded(state)))
            sim.step(*ctrl.compute(state, ref, sim.dt, grounded=flight.grounded(state)))
    finally:
        sim.close()
    return samples


def time_steps(samples, steps):
    truth = load_vehicle()
    for name, (cls, kind) in KINDS.items():
        cfg = mission_config(kind)
        ctrl = cls(cfg, controller_model(cfg, vehicle=truth))
        times = np.empty(steps)
        for k in range(steps):
            state, ref, grounded = samples[k % len(samples)]
            start = time.perf_counter()
            ctrl.compute(state, ref, 1e-3, grounded=grounded)
            times[k] = time.perf_counter() - start
        print(f'{name:12s} compute(): mean {1e6 * times.mean():6.1f} us, median {1e6 * np.median(times):6.1f} us, '
              f'p99 {1e6 * np.percentile(times, 99):6.1f} us over {steps} steps')


def time_node_path(samples, steps):
    """What the PController node does per odometry message but the publishing: the serialized odometry's bytes
    -> stamp and state (wire.raw_odometry) -> ControlTick (flight phase, compute) -> Wrench message."""
    try:
        import io

        import rospy
        from geometry_msgs.msg import Wrench

        from quad_control.nodes.controller import answer_odometry
        from quad_control.ros.odometry import state_to_odometry
    except ImportError as err:
        print(f'node path: skipped ({err})')
        return
    truth = load_vehicle()
    cfg = mission_config('passivity')
    tick = ControlTick(PController(cfg, controller_model(cfg, vehicle=truth)), cfg)
    tick.set_trajectory(demo_trajectory(samples[0][0]))
    raws = []
    for k, (s, _, _) in enumerate(samples):
        buff = io.BytesIO()
        state_to_odometry(s, rospy.Time.from_sec(1e-3 * k)).serialize(buff)
        raws.append(buff.getvalue())
    wrench = Wrench()
    times = np.empty(steps)
    for k in range(steps):
        raw = raws[k % len(raws)]
        start = time.perf_counter()
        _, _, out = answer_odometry(tick, raw, start)
        wrench.force.z = float(out.thrust)
        wrench.torque.x, wrench.torque.y, wrench.torque.z = (float(v) for v in out.torque)
        times[k] = time.perf_counter() - start
    print(f'PController node path (odometry bytes -> wrench, no publish): mean {1e6 * times.mean():6.1f} us, '
          f'median {1e6 * np.median(times):6.1f} us, p99 {1e6 * np.percentile(times, 99):6.1f} us')


def hover(truth, cls, cfg, seconds, goal_offset=None):
    sim = simulator(truth, world=None, spawn_enu=(0.0, 0.0, 2.0))
    sim.set_rotor_speeds([np.sqrt(truth.mass * GRAVITY / 4.0 / truth.motor_constant)] * 4)
    ctrl = cls(cfg, controller_model(cfg, vehicle=truth))
    try:
        start = sim.state()
        positions = []
        for k in range(int(seconds / sim.dt)):
            goal = start.position + (goal_offset if goal_offset is not None and k >= 2000 else 0.0)
            state = sim.state()
            positions.append(state.position)
            sim.step(*ctrl.compute(state, Reference.hover(goal, start.euler[2]), sim.dt))
    finally:
        sim.close()
    return np.array(positions) - start.position, ctrl


def figures():
    truth = load_vehicle()
    cfg = mission_config('passivity')
    model = controller_model(cfg, vehicle=truth)
    true_force = np.array([WIND_ENU[1], WIND_ENU[0], (truth.mass - model.mass) * GRAVITY])
    err, ctrl = hover(truth, PController, cfg, 10.0)
    print(f'PController hover 10 s: steady error (last 2 s) max {1e3 * np.abs(err[-2000:]).max():.2f} mm; '
          f'force estimate {np.round(ctrl.estimate[:3], 4).tolist()} N vs unmodelled {np.round(true_force, 4)} N '
          f'({100 * np.linalg.norm(ctrl.estimate[:3] - true_force) / np.linalg.norm(true_force):.2f}% off)')
    for name, (cls, kind) in KINDS.items():
        c = mission_config(kind, estimator=False, kpi=0.0)
        err, _ = hover(truth, cls, c, 10.0)
        if kind == 'hierarchical':
            expected = [0.0, 1.0 / (model.mass * c.kp), (truth.mass / model.mass - 1.0) * GRAVITY / c.kp]
        else:
            expected = true_force / c.kp
        print(f'{name} without estimator/integral: steady error {np.round(err[-500:].mean(axis=0), 4).tolist()} m'
              f', predicted {np.round(expected, 4).tolist()} m')
    err, _ = hover(truth, PController, cfg, 10.0, goal_offset=np.array([1.0, 0.0, 0.0]))
    step = err[2000:, 0]
    inside = np.abs(step - 1.0) > 0.02
    settle = (np.nonzero(inside)[0][-1] + 1) * 1e-3 if inside.any() else 0.0
    print(f'PController 1 m step: overshoot {100 * max(step.max() - 1.0, 0.0):.1f}%, '
          f'settling (2 cm) {settle:.2f} s')


def mission():
    from quad_control.mapping.occupancy import load_map
    from quad_control.planning.config import PlannerConfig
    from quad_control.planning.mission import load_mission
    from quad_control.planning.planner import APPlanner2D
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        planner = APPlanner2D(PlannerConfig.from_dict(yaml.safe_load(stream) or {}))
    waypoints, steady = load_mission(os.path.join(ROOT, 'config', 'mission.yaml'))
    result = planner.plan(waypoints, steady, load_map(os.path.join(ROOT, 'worlds', 'maps', 'arena.yaml')))
    if not result.ok:
        print(f'mission: planning failed: {result.reason}')
        return
    truth = load_vehicle()
    for name, (cls, kind) in KINDS.items():
        cfg = mission_config(kind)
        sim = simulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0))
        try:
            log = fly(sim, cls(cfg, controller_model(cfg, vehicle=truth)), result.trajectory, cfg,
                      result.trajectory.duration + 10.0)
        finally:
            sim.close()
        climbed = log.time[np.argmax(log.position[:, 2] < waypoints[1][2] + 0.1)]  # within 10 cm of 1 m up
        m = log.mask(Phase.TRACKING, Phase.HOVERING) & (log.time > climbed)
        print(f'mission with {name}: max position error {100 * np.nanmax(log.position_error[m]):.2f} cm, '
              f'rms {100 * np.sqrt(np.nanmean(log.position_error[m] ** 2)):.2f} cm, max yaw error '
              f'{np.nanmax(log.yaw_error[m]):.4f} rad (after the take-off, t > {climbed:.1f} s); landed '
              f'{100 * np.linalg.norm(log.position[-1, :2] - waypoints[-1][:2]):.2f} cm from the last waypoint, '
              f'phase {log.phase[-1].value}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--steps', type=int, default=20000)
    parser.add_argument('--figures', action='store_true')
    parser.add_argument('--mission', action='store_true')
    args = parser.parse_args()
    samples = record_states(load_vehicle())
    time_steps(samples, args.steps)
    time_node_path(samples, args.steps)
    if args.figures:
        figures()
    if args.mission:
        mission()


if __name__ == '__main__':
    main()
