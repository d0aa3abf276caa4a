"""Fuzz of the APPlanner2D node: random and malformed /planRequest messages; is every one answered, safely?

Starts a private ROS master and the planner node (config/planner.yaml), then sends requests of these kinds,
drawn at random (seeded): valid requests on random maps; poses in and out of the map; NaN/inf poses and
steady times; huge and negative steady times; altitudes under the ground and far above the ceiling; huge yaws;
empty maps (the planner reuses its last map) and garbage maps (inconsistent sizes, bad resolution or origin,
values out of range, rotated, too many obstacles, 1 x 1); maps with unknown cells; poses inside or right
next to obstacles; 0- and 1-pose requests; random bytes and truncated messages. For each it waits for the
/planStatus line that answers it and, for an accepted plan, the /trajectory, which it checks independently
against the map the planner holds (unknown cells counted occupied): the exact distance from every planned
position to the occupied cells (the vehicle's radius from the URDF + clearanceMargin) and the speed's norm
(maxVel_p). It prints: answered, refused by reason, crashed (node died, or an internal error), hung (no
answer within maxPlanTime + 10 s), plans violating the clearance bound, plans violating the speed bound.

Usage (inside `source script/env.sh`): python3 bench/fuzz_planner.py [--requests 1000] [--seed 1]
This takes minutes; it is not a test. Exit status 1 when anything crashed, hung or violated a bound.
"""
import argparse
import collections
import io
import math
import os
import re
import sys
import threading
import time

import numpy as np
import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_planner import RosGraph, pre_encoded_class  # noqa: E402

from quad_control.mapping.analyzer import MapAnalyzer  # noqa: E402
from quad_control.mapping.occupancy import OccupancyMap  # noqa: E402
from quad_control.planning.config import PlannerConfig  # noqa: E402
from quad_control.planning.distance import exact_clearance  # noqa: E402
from quad_control.planning.planner import APPlanner2D, BadRequest  # noqa: E402
from quad_control.vehicle import load_vehicle  # noqa: E402


# ----------------------------------------------------------------------------------------------- requests
def random_map(rng, unknown=False):
    """A square arena (5-20 m at 0.1 m, or 10 m at 0.05 m) with a wall and 0-8 discs and boxes."""
    res = 0.05 if rng.random() < 0.2 else 0.1
    size = int(rng.integers(50, 201)) if res == 0.1 else 200
    side = size * res
    data = np.zeros((size, size), dtype=np.int8)
    centres = (np.arange(size) + 0.5) * res
    cx, cy = np.meshgrid(centres, centres)
    if rng.random() < 0.7:
        data[(np.minimum(cx, cy) < 0.2) | (np.maximum(cx, cy) > side - 0.2)] = 100
    for _ in range(int(rng.integers(0, 9))):
        x, y = rng.uniform(0.5, side - 0.5, 2)
        if rng.random() < 0.5:
            data[np.hypot(cx - x, cy - y) < rng.uniform(0.1, 0.2 * side)] = 100
        else:
            hx, hy = rng.uniform(0.05, 0.15 * side, 2)
            data[(np.abs(cx - x) < hx) & (np.abs(cy - y) < hy)] = 100
    if unknown:
        for _ in range(int(rng.integers(1, 4))):
            x, y = rng.uniform(0.0, side, 2)
            data[(np.abs(cx - x) < rng.uniform(0.2, 0.3 * side)) & (np.abs(cy - y) < rng.uniform(0.2, 0.3 * side))] = -1
    origin = (float(rng.uniform(-20, 5)), float(rng.uniform(-20, 5)), 0.0)
    return OccupancyMap(data, res, origin)


def pose_in(rng, occ, margin=0.0):
    """A random NED pose inside the map ``occ`` (or ``margin`` m beyond its edges)."""
    w, h = occ.width * occ.resolution, occ.height * occ.resolution
    east = occ.origin[0] + rng.uniform(-margin, w + margin)
    north = occ.origin[1] + rng.uniform(-margin, h + margin)
    return [north, east, -rng.uniform(0.0, 3.0), rng.uniform(-math.pi, math.pi)]


def free_pose(rng, occ, clearance):
    """A pose at least ``clearance`` m from occupied and unknown cells (else any pose in the map)."""
    blocked = (occ.data > 50) | (occ.data < 0)
    cells = int(math.ceil(clearance / occ.resolution))
    for _ in range(100):
        pose = pose_in(rng, occ)
        r = int((pose[0] - occ.origin[1]) / occ.resolution)
        c = int((pose[1] - occ.origin[0]) / occ.resolution)
        if cells <= r < occ.height - cells and cells <= c < occ.width - cells \
                and not blocked[r - cells:r + cells + 1, c - cells:c + cells + 1].any():
            return pose
    return pose


def near_obstacle_pose(rng, occ):
    """A pose 0-0.5 m from an occupied cell (beside it, not in it), or any pose when there is none."""
    rr, cc = np.nonzero(occ.data > 50)
    if not len(rr):
        return pose_in(rng, occ)
    k = int(rng.integers(len(rr)))
    angle, dist = rng.uniform(0, 2 * math.pi), rng.uniform(0.5 * occ.resolution, 0.5)
    north = occ.origin[1] + (rr[k] + 0.5) * occ.resolution + dist * math.sin(angle)
    east = occ.origin[0] + (cc[k] + 0.5) * occ.resolution + dist * math.cos(angle)
    return [north, east, -1.0, 0.0]


def grid_msg(occ=None, width=None, height=None, resolution=None, origin=None, data=None, yaw=0.0):
    """A nav_msgs/OccupancyGrid, consistent from ``occ`` unless fields are overridden (to break it)."""
    from nav_msgs.msg import OccupancyGrid
    msg = OccupancyGrid()
    if occ is not None:
        width, height = width or occ.width, height or occ.height
        resolution = occ.resolution if resolution is None else resolution
        origin = origin or occ.origin
        data = occ.data.ravel().tolist() if data is None else data
    msg.info.width, msg.info.height = width or 0, height or 0
    msg.info.resolution = resolution or 0.0
    msg.info.origin.position.x, msg.info.origin.position.y = (origin or (0.0, 0.0))[:2]
    msg.info.origin.orientation.z, msg.info.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    msg.data = list(data or [])
    return msg


def request_bytes(poses, steady, grid):
    from geometry_msgs.msg import Point

    from quad_control.msg import PlanRequest, UAVPose
    msg = PlanRequest(q=[UAVPose(position=Point(*p[:3]), yaw=p[3]) for p in poses], steadyTime=list(steady),
                      map=grid)
    out = io.BytesIO()
    msg.serialize(out)
    return out.getvalue()


class Generator:
    """Random requests (serialised PlanRequest bytes), each with its kind, over a pool of random maps."""

    KINDS = ('valid', 'valid', 'valid', 'valid_reuse', 'unknown_cells', 'in_out_of_map', 'not_finite',
             'huge_steady', 'negative_steady', 'altitude', 'huge_yaw', 'inside_obstacle', 'near_obstacle',
             'few_poses', 'garbage_map', 'garbage_bytes', 'truncated', 'many_obstacles', 'far_apart')

    def __init__(self, seed, clearance):
        self.rng = np.random.default_rng(seed)
        self.clearance = clearance
        self.last_map = random_map(self.rng)

    def next(self):  # noqa: C901 - one branch per kind of request, side by side
        rng = self.rng
        kind = self.KINDS[int(rng.integers(len(self.KINDS)))]
        occ = random_map(rng, unknown=(kind == 'unknown_cells'))
        poses = [free_pose(rng, occ, self.clearance + 0.1) for _ in range(int(rng.integers(2, 5)))]
        steady = rng.uniform(0.0, 2.0, len(poses) - 1).tolist()
        grid = grid_msg(occ)
        if kind == 'valid_reuse':
            occ, grid = self.last_map, grid_msg()
            poses = [free_pose(rng, occ, self.clearance + 0.1) for _ in range(len(poses))]
        elif kind == 'in_out_of_map':
            poses = [pose_in(rng, occ, margin=3.0) for _ in poses]
        elif kind == 'not_finite':
            bad = [math.nan, math.inf, -math.inf][int(rng.integers(3))]
            if rng.random() < 0.5:
                poses[int(rng.integers(len(poses)))][int(rng.integers(4))] = bad
            else:
                steady[int(rng.integers(len(steady)))] = bad
        elif kind == 'huge_steady':
            steady[int(rng.integers(len(steady)))] = float(10 ** rng.uniform(3, 300))
        elif kind == 'negative_steady':
            steady[int(rng.integers(len(steady)))] = -float(rng.uniform(0.01, 10))
        elif kind == 'altitude':
            poses[int(rng.integers(len(poses)))][2] = float(rng.choice([-1000.0, -1e12, -10.5, 0.5, 1e6]))
        elif kind == 'huge_yaw':
            poses[int(rng.integers(len(poses)))][3] = float(rng.choice([1e300, -1e300, 7.0, 1e9, 6.2]))
        elif kind == 'inside_obstacle':
            rr, cc = np.nonzero(occ.data > 50)
            if len(rr):
                k = int(rng.integers(len(rr)))
                poses[-1][:2] = [occ.origin[1] + (rr[k] + 0.5) * occ.resolution,
                                 occ.origin[0] + (cc[k] + 0.5) * occ.resolution]
        elif kind == 'near_obstacle':
            poses[int(rng.integers(len(poses)))] = near_obstacle_pose(rng, occ)
        elif kind == 'few_poses':
            poses = poses[:int(rng.integers(0, 2))]
        elif kind == 'garbage_map':
            grid = self._garbage_map(occ)
        elif kind == 'garbage_bytes':
            return kind, rng.integers(0, 256, int(rng.integers(0, 2000)), dtype=np.uint8).tobytes()
        elif kind == 'truncated':
            data = request_bytes(poses, steady, grid)
            return kind, data[:int(rng.integers(0, len(data)))]
        elif kind == 'many_obstacles':
            data = np.zeros((100, 100), dtype=np.int8)
            data[5:95:3, 5:95:3] = 100  # 900 single-cell obstacles
            occ = OccupancyMap(data, 0.1, (0.0, 0.0, 0.0))
            grid = grid_msg(occ)
        elif kind == 'far_apart':
            poses = [pose_in(rng, occ) for _ in range(int(rng.integers(2, 30)))]
        if kind in ('valid', 'unknown_cells'):
            self.last_map = occ
        return kind, request_bytes(poses, steady, grid)

    def _garbage_map(self, occ):
        rng = self.rng
        choice = int(rng.integers(8))
        if choice == 0:
            return grid_msg(occ, width=occ.width + 1)  # data size != width x height
        if choice == 1:
            return grid_msg(occ, resolution=float(rng.choice([-0.1, math.nan, math.inf, 1e-30])))
        if choice == 2:
            return grid_msg(occ, origin=(math.nan, 0.0))
        if choice == 3:
            values = occ.data.ravel().copy()
            values[int(rng.integers(len(values)))] = int(rng.choice([101, 127, -2, -128]))
            return grid_msg(occ, data=values.tolist())
        if choice == 4:
            return grid_msg(occ, yaw=float(rng.uniform(0.1, 3.0)))
        if choice == 5:
            return grid_msg(width=1, height=1, resolution=0.1, data=[0])
        if choice == 6:
            return grid_msg(width=3, height=2, resolution=0.1, data=[100] * 6)
        w, h = int(rng.integers(2, 60)), int(rng.integers(2, 60))  # noise: maybe hundreds of obstacles
        return grid_msg(width=w, height=h, resolution=0.1, data=rng.choice([-1, 0, 100], w * h).tolist())


# ----------------------------------------------------------------------------------------------- checking
class Mirror:
    """The map the node holds: the same bytes decoded, accepted by the same checks (APPlanner2D.set_map)."""

    def __init__(self, config, radius):
        self.planner = APPlanner2D(config, vehicle_radius=radius)
        self.raw = None
        self._analysis = None

    def feed(self, data):
        from quad_control.ros.plan_msgs import FastPlanRequest
        msg = FastPlanRequest()
        try:
            msg.deserialize(data)
        except Exception:  # noqa: BLE001 - the node's rospy would drop what it cannot decode
            return
        if msg.error or msg.occupancy is None or not msg.occupancy.data.size:
            return
        try:
            self.planner.set_map(msg.occupancy)
        except BadRequest:
            return
        if self.raw is not msg.occupancy:
            self.raw, self._analysis = msg.occupancy, None

    def analysis(self):
        """MapAnalysis of the held map with unknown cells occupied, computed here (not the planner's)."""
        if self._analysis is None:
            data = np.where(self.raw.data < 0, 100, self.raw.data).astype(np.int8)
            self._analysis = MapAnalyzer().analyze(OccupancyMap(data, self.raw.resolution, self.raw.origin))
        return self._analysis


def reason_key(text):
    """A refusal's reason without its numbers, poses and lists (so that like refusals count together)."""
    text = re.sub(r'^refused: ', '', text)
    text = re.sub(r'\(ENU [^)]*\)\)?', '', text)
    text = re.sub(r'\([^()]*\)|\[[^\]]*\]', '', text)
    text = re.sub(r'-?\b\d[\d.e+-]*\b|\bnan\b|-?\binf\b', '#', text)
    text = re.sub(r'pose # at NED', 'pose', text)
    return re.sub(r'\s+', ' ', text).strip()[:90]


# ----------------------------------------------------------------------------------------------- the run
def main():  # noqa: C901 - one loop that tallies
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--requests', type=int, default=1000)
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args()
    with open(os.path.join(ROOT, 'config', 'planner.yaml')) as stream:
        params = yaml.safe_load(stream)
    params.update(showPath=False, showPathPoints=False)
    config = PlannerConfig.from_dict(params)
    radius = load_vehicle().radius
    bound = max(config.minClearance, radius + config.clearanceMargin)
    print(f'fuzz: {args.requests} requests, seed {args.seed}; clearance bound {bound:.3f} m '
          f'(radius {radius:.3f} + margin {config.clearanceMargin}), speed bound maxVel_p = {config.maxVel_p} m/s')

    import rospy
    from std_msgs.msg import String

    from quad_control.msg import PlanRequest
    from quad_control.ros.wire.fast_trajectory import FastTrajectory

    PreEncoded = pre_encoded_class()
    graph = RosGraph(params)
    node = graph.procs[-1]
    tally = collections.Counter()
    refused, kinds, worst = collections.Counter(), collections.Counter(), {'clearance': math.inf, 'speed': 0.0}
    lock = threading.Condition()
    statuses, trajectories = [], []
    try:
        rospy.init_node('fuzz_planner', anonymous=True, disable_signals=True)

        def add(target, msg):
            with lock:
                target.append(msg)
                lock.notify_all()

        rospy.Subscriber('/planStatus', String, lambda m: add(statuses, m.data), queue_size=100)
        rospy.Subscriber('/trajectory', FastTrajectory, lambda m: add(trajectories, m.arrays), queue_size=10,
                         buff_size=1 << 26)
        pub = rospy.Publisher('/planRequest', PlanRequest, queue_size=100)

        def connect():
            deadline = time.monotonic() + 30
            while pub.get_num_connections() == 0 and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)  # the node's latched publishers reach our subscribers

        def wait(target, count, timeout):
            deadline = time.monotonic() + timeout
            with lock:
                while len(target) <= count and time.monotonic() < deadline and node.poll() is None:
                    lock.wait(0.1)
                return len(target) > count

        connect()
        mirror = Mirror(config, radius)
        gen = Generator(args.seed, bound)
        start = time.monotonic()
        for k in range(args.requests):
            kind, data = gen.next()
            kinds[kind] += 1
            mirror.feed(data)
            n_status, n_traj = len(statuses), len(trajectories)
            pub.publish(PreEncoded(data))
            if not wait(statuses, n_status, config.maxPlanTime + 10.0):
                if node.poll() is not None:
                    tally['crashed'] += 1
                    print(f'  request {k} ({kind}): the node died (exit {node.returncode}); restarting it')
                    graph.close()
                    graph = RosGraph(params)
                    node = graph.procs[-1]
                    connect()
                else:
                    tally['hung'] += 1
                    print(f'  request {k} ({kind}): no answer within {config.maxPlanTime + 10.0:.0f} s')
                continue
            tally['answered'] += 1
            text = statuses[n_status]
            if 'internal error' in text:
                tally['crashed'] += 1
                print(f'  request {k} ({kind}): {text}')
                continue
            if text.startswith('refused'):
                refused[reason_key(text)] += 1
                continue
            tally['planned'] += 1
            if not wait(trajectories, n_traj, 10.0):
                tally['hung'] += 1
                print(f'  request {k} ({kind}): "{text[:60]}" but no /trajectory')
                continue
            traj = trajectories[n_traj]
            analysis = mirror.analysis()
            clearance = (exact_clearance(traj.position[:, :2], analysis).min() if analysis.obstacles
                         else math.inf)
            speed = float(np.linalg.norm(traj.velocity, axis=1).max())
            worst['clearance'] = min(worst['clearance'], clearance)
            worst['speed'] = max(worst['speed'], speed)
            if clearance < bound:
                tally['clearance_violations'] += 1
                print(f'  request {k} ({kind}): plan passes {clearance:.3f} m from an obstacle')
            if config.maxVel_p > 0 and speed > config.maxVel_p * (1 + 1e-9):
                tally['speed_violations'] += 1
                print(f'  request {k} ({kind}): plan reaches {speed:.4f} m/s')
            if (k + 1) % 100 == 0:
                print(f'  ... {k + 1} requests, {time.monotonic() - start:.0f} s')
        elapsed = time.monotonic() - start
    finally:
        rospy.signal_shutdown('fuzz done')
        graph.close()
    print(f'requests: {args.requests} in {elapsed:.0f} s; kinds: '
          + ', '.join(f'{name} {count}' for name, count in sorted(kinds.items())))
    print(f"answered: {tally['answered']} (plans: {tally['planned']}, refused: {sum(refused.values())})")
    print('refused by reason:')
    for reason, count in refused.most_common():
        print(f'  {count:5d}  {reason}')
    print(f"crashed: {tally['crashed']}")
    print(f"hung: {tally['hung']}")
    print(f"plans violating the clearance bound ({bound:.3f} m): {tally['clearance_violations']} "
          f"(least clearance of a plan: {worst['clearance']:.3f} m)")
    print(f"plans violating the speed bound ({config.maxVel_p} m/s): {tally['speed_violations']} "
          f"(highest speed of a plan: {worst['speed']:.4f} m/s)")
    bad = tally['crashed'] + tally['hung'] + tally['clearance_violations'] + tally['speed_violations']
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
