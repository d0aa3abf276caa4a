"""Benchmark of APPlanner2D: planning CPU/wall time of the core, and request -> /trajectory latency of the node.

For the arena mission (config/planner.yaml, config/mission.yaml) and for a generated 801 x 801 map with 30
obstacles, it prints:
  * core: planning wall and CPU time (first plan, which analyses the map, and the median of re-plans);
  * node: latency from publishing a PlanRequest (with its map) to the arrival of /trajectory at a subscriber,
    with showPath and showPathPoints on and a nav_msgs/Path subscriber attached to /debugPath (decoding it as
    RViz would); first request (map analysed) and the median of the following ones (same map, so the
    planner's analysis is reused). The clock starts when the already encoded request is published and stops
    when /trajectory arrives, before decoding (rospy.AnyMsg); the decode time of the standard genpy message
    is printed apart.

Usage (inside `source script/env.sh`): python3 bench/bench_planner.py [--requests 7] [--skip-ros] [--skip-large]
It starts its own ROS master on a free port and the planner node, and stops both at the end.
"""
import argparse
import io
import os
import statistics
import subprocess
import sys
import threading
import time

import numpy as np
import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
sys.path.insert(0, ROOT)

from quad_control.evaluation.runner import free_port  # noqa: E402
from quad_control.mapping.occupancy import OccupancyMap, load_map  # noqa: E402
from quad_control.planning.config import PlannerConfig  # noqa: E402
from quad_control.planning.mission import load_mission  # noqa: E402
from quad_control.planning.planner import APPlanner2D  # noqa: E402
from quad_control.planning.summary import plan_summary  # noqa: E402


def large_map(seed=7, size=801, resolution=0.05, obstacles=30):
    """A closed square arena of ``size`` cells (40 m at 5 cm) with ``obstacles`` discs and boxes (seeded)."""
    rng = np.random.default_rng(seed)
    data = np.zeros((size, size), dtype=np.int8)
    half = size * resolution / 2
    centres = -half + (np.arange(size) + 0.5) * resolution
    cx, cy = np.meshgrid(centres, centres)
    border = np.maximum(np.abs(cx), np.abs(cy))
    data[(border > half - 1.0) & (border < half - 0.85)] = 100  # the outer wall, 0.15 m thick
    placed = 0
    while placed < obstacles:
        x, y = rng.uniform(-half + 3.0, half - 3.0, 2)
        if min(np.hypot(x + 15, y + 15), np.hypot(x - 15, y - 15)) < 2.5:
            continue  # keep the start and the goal free
        if rng.random() < 0.5:
            data[np.hypot(cx - x, cy - y) < rng.uniform(0.2, 0.8)] = 100
        else:
            hx, hy = rng.uniform(0.15, 1.5, 2)
            data[(np.abs(cx - x) < hx) & (np.abs(cy - y) < hy)] = 100
        placed += 1
    occupancy = OccupancyMap(data, resolution, (-half, -half, 0.0))
    # NED (north, east) = ENU (y, x): from the south-west corner to the north-east one, 1 m up.
    waypoints = np.array([[-15.0, -15.0, 0.0, 0.0], [-15.0, -15.0, -1.0, 0.0], [15.0, 15.0, -1.0, np.pi / 4]])
    return occupancy, waypoints, np.array([0.5, 0.5])


def core_figures(name, config, occupancy, waypoints, steady, repeats):
    planner = APPlanner2D(config)
    walls, cpus = [], []
    for _ in range(repeats + 1):
        wall, cpu = time.perf_counter(), time.process_time()
        result = planner.plan(waypoints, steady, occupancy)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    summary = plan_summary(result.trajectory, occupancy, waypoints, result.escapes) if result.ok else {}
    print(f'[{name}] core: {result.status.value}; {len(result.trajectory)} points, '
          f'{result.trajectory.duration:.1f} s, {len(result.escapes)} escape(s)')
    print(f'[{name}] core: first plan (map analysis) {1e3 * walls[0]:.1f} ms wall / {1e3 * cpus[0]:.1f} ms CPU; '
          f're-plan median {1e3 * statistics.median(walls[1:]):.1f} ms wall / '
          f'{1e3 * statistics.median(cpus[1:]):.1f} ms CPU over {repeats}')
    if summary:
        print(f"[{name}] core: path {summary['path_length']:.2f} m, min clearance "
              f"{summary['min_clearance_any']:.3f} m, max |a| {summary['max_acceleration']:.3f} m/s^2")
    return result


class RosGraph:
    """A private master and an APPlanner2D node with the given parameters (stopped by :meth:`close`)."""

    def __init__(self, params):
        self.env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{free_port()}')
        os.environ['ROS_MASTER_URI'] = self.env['ROS_MASTER_URI']
        port = self.env['ROS_MASTER_URI'].rsplit(':', 1)[1]
        self.procs = [subprocess.Popen(['rosmaster', '--core', '-p', port], env=self.env,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        import rosgraph
        deadline = time.monotonic() + 20
        while not rosgraph.is_master_online(self.env['ROS_MASTER_URI']):
            if time.monotonic() > deadline:
                raise RuntimeError('the ROS master did not start')
            time.sleep(0.1)
        args = [f'_{k}:={v if not isinstance(v, bool) else str(v).lower()}' for k, v in params.items()]
        self.procs.append(subprocess.Popen(['rosrun', 'quad_control', 'APPlanner2D', '__name:=bench_planner']
                                           + args, env=self.env, stdout=subprocess.DEVNULL,
                                           stderr=subprocess.DEVNULL))

    def close(self):
        for proc in reversed(self.procs):
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()


def pre_encoded_class():
    """A PlanRequest whose serialisation is a fixed byte string."""
    from quad_control.msg import PlanRequest

    class PreEncoded(PlanRequest):
        __slots__ = ('_bytes',)

        def __init__(self, data):
            super().__init__()
            self._bytes = data

        def serialize(self, buff):
            buff.write(self._bytes)

    return PreEncoded


def node_latency(cases, config_params, requests):
    """Request -> /trajectory latency of the node, for each (name, map, waypoints, steady) of ``cases``."""
    import rospy
    from geometry_msgs.msg import Point
    from nav_msgs.msg import Path
    from std_msgs.msg import String

    from quad_control.msg import PlanRequest, Trajectory, UAVPose
    from quad_control.ros.map_msgs import occupancy_to_msg

    PreEncoded = pre_encoded_class()
    graph = RosGraph(dict(config_params, showPath=True, showPathPoints=True))
    try:
        rospy.init_node('bench_planner_client', anonymous=True, disable_signals=True)
        arrived, statuses, paths = [], [], []
        event = threading.Event()

        def on_trajectory(msg):
            arrived.append((time.perf_counter(), msg._buff))
            event.set()

        # A receive buffer that holds the whole 3 MB message (rospy's advice for large messages).
        rospy.Subscriber('/trajectory', rospy.AnyMsg, on_trajectory, queue_size=10, buff_size=1 << 24)
        rospy.Subscriber('/debugPath', Path, lambda m: paths.append(len(m.poses)), queue_size=10)
        rospy.Subscriber('/planStatus', String, lambda m: statuses.append(m.data), queue_size=10)
        pub = rospy.Publisher('/planRequest', PlanRequest, queue_size=10)
        deadline = time.monotonic() + 30
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)  # the planner's publishers connect to our subscribers
        for name, occupancy, waypoints, steady in cases:
            request = PlanRequest(q=[UAVPose(position=Point(*p[:3]), yaw=p[3]) for p in waypoints.tolist()],
                                  steadyTime=list(map(float, steady)), map=occupancy_to_msg(occupancy))
            # Encoded once here, so the timing starts when the request's bytes are handed to rospy (genpy takes
            # tens of ms to encode a large map: the sender's cost, paid once by the Manager).
            encoded = io.BytesIO()
            request.serialize(encoded)
            request = PreEncoded(encoded.getvalue())
            latencies = []
            for _ in range(requests):
                event.clear()
                start = time.perf_counter()
                pub.publish(request)
                if not event.wait(60.0):
                    print(f'[{name}] node: no /trajectory within 60 s; status {statuses[-1:]}')
                    return
                latencies.append(arrived[-1][0] - start)
                time.sleep(0.5)  # let the /debugPath subscriber decode before the next request
            decode = time.perf_counter()
            points = len(Trajectory().deserialize(arrived[-1][1]).points)
            decode = time.perf_counter() - decode
            warm = latencies[1:]
            print(f'[{name}] node: request -> /trajectory: first (map analysed) {1e3 * latencies[0]:.1f} ms, '
                  f'median of the next {len(warm)}: {1e3 * statistics.median(warm):.1f} ms '
                  f'(min {1e3 * min(warm):.1f}, max {1e3 * max(warm):.1f}); '
                  f'/debugPath received {len(paths)}x ({paths[-1] if paths else 0} poses)')
            print(f'[{name}] node: decoding the {points}-point Trajectory as genpy objects takes '
                  f'{1e3 * decode:.0f} ms at the subscriber '
                  '(quad_control.ros.wire.fast_trajectory.FastTrajectory avoids it)')
            print(f'[{name}] node: last status: {statuses[-1] if statuses else "none"}')
    finally:
        rospy.signal_shutdown('benchmark done')
        graph.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--requests', type=int, default=7, help='requests per map (>= 6: 1 cold + 5 warm)')
    parser.add_argument('--repeats', type=int, default=7, help='core re-plans per map')
    parser.add_argument('--skip-ros', action='store_true')
    parser.add_argument('--skip-large', action='store_true')
    args = parser.parse_args()
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        params = yaml.safe_load(stream)
    config = PlannerConfig.from_dict(params)
    cases = [('arena',) + (load_map(os.path.join(ROOT, 'worlds', 'maps', 'arena.yaml')),)
             + load_mission(os.path.join(ROOT, 'config', 'mission.yaml'))]
    if not args.skip_large:
        cases.append(('801x801, 30 obstacles',) + large_map())
    for name, occupancy, waypoints, steady in cases:
        core_figures(name, config, occupancy, waypoints, steady, args.repeats)
    if not args.skip_ros:
        # One node for both maps: the first request on each map pays its analysis.
        node_latency(cases, params, max(args.requests, 6))


if __name__ == '__main__':
    main()
