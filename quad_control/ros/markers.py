"""What RViz draws of a mission, built from arrays: the flown trail, the waypoints with their labels, the desired
point, and the world's OctoMap as voxels coloured by height.

No rospy here (only the message classes), so every function runs in a unit test without a master; the node
(:mod:`quad_control.nodes.visualizer`) feeds it the decoded odometry, references and plan requests. Inputs
are world NED (as the package's topics carry them) unless a name says ENU; every marker and the trail are in
the frame ``world`` (ENU), RViz's fixed frame in ``config/mission.rviz``, so RViz needs no transform to draw
them.
"""
from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from geometry_msgs.msg import Point, Pose, PoseStamped
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from quad_control import frames
from quad_control.mapping.projection import OctreeLeaves

FloatArray = npt.NDArray[np.float64]

FRAME = 'world'
"""Frame of every marker and of the trail (ENU)."""

WAYPOINT_COLOR = (1.0, 0.55, 0.0, 1.0)
LABEL_COLOR = (1.0, 1.0, 1.0, 1.0)
LEG_COLOR = (1.0, 0.55, 0.0, 0.5)
DESIRED_COLOR = (0.0, 0.9, 0.2, 1.0)


class TrailDecimator:
    """The flown path as points at most ``spacing`` apart along it, bounded to ``max_points``.

    A sample is kept each time the path length since the first sample crosses another multiple of ``spacing``
    (vectorised over a batch, carried across batches), so the trail's density does not depend on the
    odometry's rate nor on how the batches are cut. When more than ``max_points`` are kept, every other point
    is dropped and the spacing doubles: the whole flight stays drawn, more coarsely.

    Parameters
    ----------
    spacing : path length [m] between kept points, > 0.
    max_points : bound on the kept points, >= 2.
    """

    def __init__(self, spacing: float = 0.05, max_points: int = 5000):
        if not (math.isfinite(spacing) and spacing > 0.0):
            raise ValueError(f'trail spacing must be a finite length > 0 m, got {spacing!r}')
        if int(max_points) < 2:
            raise ValueError(f'trail max_points must be >= 2, got {max_points!r}')
        self.spacing = self._spacing = float(spacing)
        self.max_points = int(max_points)
        self._kept: list[FloatArray] = []
        self._count = 0
        self._last: FloatArray | None = None  # newest sample seen, (3,)
        self._length = 0.0  # path length up to the newest sample [m]

    def extend(self, positions: npt.ArrayLike) -> int:
        """Add samples (N, 3) in time order [m, any frame]; returns how many were kept."""
        p = np.asarray(positions, dtype=float).reshape(-1, 3)
        p = p[np.isfinite(p).all(axis=1)]
        if not len(p):
            return 0
        previous = p[:1] if self._last is None else self._last[None]
        steps = np.linalg.norm(np.diff(np.vstack([previous, p]), axis=0), axis=1)
        length = self._length + np.cumsum(steps)
        before = np.concatenate([[self._length], length[:-1]])
        # Point k is kept when the length crosses a multiple of spacing between sample k-1 and k.
        keep = np.floor(length / self.spacing) > np.floor(before / self.spacing)
        if self._last is None:
            keep[0] = True
        kept = p[keep]
        if len(kept):
            self._kept.append(kept)
            self._count += len(kept)
        self._last, self._length = p[-1].copy(), float(length[-1])
        if self._count > self.max_points:
            self._coarsen()
        return int(len(kept))

    def _coarsen(self) -> None:
        points = self.kept_points()
        while len(points) > self.max_points:
            points = points[::2]
            self.spacing *= 2.0
        self._kept, self._count = [points], len(points)

    def kept_points(self) -> FloatArray:
        """(M, 3) the kept samples, oldest first."""
        if not self._kept:
            return np.zeros((0, 3))
        if len(self._kept) > 1:
            self._kept = [np.vstack(self._kept)]
        return self._kept[0]

    def points(self) -> FloatArray:
        """(M, 3) the trail to draw: the kept samples and the newest one (the trail reaches the vehicle)."""
        kept = self.kept_points()
        if self._last is None or (len(kept) and np.array_equal(kept[-1], self._last)):
            return kept
        return np.vstack([kept, self._last[None]])

    def clear(self) -> None:
        """Forget every sample (a new flight) and restore the first spacing."""
        self.__init__(self._spacing, self.max_points)


def _point(xyz) -> Point:
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def _color(rgba) -> ColorRGBA:
    return ColorRGBA(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))


def _yaw_quaternion(yaw_enu: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, math.sin(0.5 * yaw_enu), math.cos(0.5 * yaw_enu)


def _marker(kind: int, ns: str, marker_id: int, stamp, scale, color=None) -> Marker:
    m = Marker(type=kind, ns=ns, id=marker_id, action=Marker.ADD)
    m.header.frame_id = FRAME
    m.header.stamp = stamp
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = scale
    if color is not None:
        m.color = _color(color)
    return m


def trail_path(points_ned: npt.ArrayLike, stamp) -> Path:
    """nav_msgs/Path in ``world`` (ENU) through the trail's points (M, 3) world NED [m]."""
    enu = frames.ned_to_enu(np.asarray(points_ned, dtype=float).reshape(-1, 3))
    path = Path()
    path.header.frame_id = FRAME
    path.header.stamp = stamp
    for xyz in enu:
        pose = PoseStamped(pose=Pose(position=_point(xyz)))
        pose.header.frame_id = FRAME
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


def waypoint_label(index: int, waypoint_ned, steady: float) -> str:
    """Text drawn over waypoint ``index``: its number, its ENU position [m] and its hover time, if any."""
    x, y, z = frames.ned_to_enu(np.asarray(waypoint_ned[:3], dtype=float))
    text = f'WP{index} ({x:.1f}, {y:.1f}, {z:.1f})'
    return text + (f' hover {steady:g} s' if steady > 0.0 else '')


def waypoint_markers(waypoints_ned: npt.ArrayLike, steady: npt.ArrayLike, stamp,
                     radius: float = 0.12, text_height: float = 0.3) -> MarkerArray:
    """Markers of a plan request: a sphere, an arrow of its yaw and a text label per waypoint, and the legs.

    Parameters
    ----------
    waypoints_ned : (K, 4) x, y, z [m] world NED and yaw [rad] NED, as PlanRequest.q.
    steady : (M,) hover time [s] after segment i (PlanRequest.steadyTime; missing values are 0); the label of
        waypoint i + 1 shows ``steady[i]``, the hover at the end of the segment that reaches it.
    stamp : the markers' header stamp.

    The array starts with a DELETEALL, so a new request replaces the markers of the previous one.
    """
    wp = np.asarray(waypoints_ned, dtype=float).reshape(-1, 4)
    hover = np.zeros(len(wp))
    s = np.asarray(steady, dtype=float).reshape(-1)[:max(len(wp) - 1, 0)]
    hover[1:1 + len(s)] = s
    enu = frames.ned_to_enu(wp[:, :3])
    yaw = frames.yaw_ned_to_enu(wp[:, 3]) if len(wp) else np.zeros(0)
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = FRAME
    out = MarkerArray(markers=[clear])
    for k, (xyz, heading) in enumerate(zip(enu, np.atleast_1d(yaw), strict=True)):
        sphere = _marker(Marker.SPHERE, 'waypoints', k, stamp, (2 * radius,) * 3, WAYPOINT_COLOR)
        sphere.pose.position = _point(xyz)
        arrow = _marker(Marker.ARROW, 'waypoint_yaw', k, stamp, (4 * radius, 0.04, 0.04), WAYPOINT_COLOR)
        arrow.pose.position = _point(xyz)
        arrow.pose.orientation.x, arrow.pose.orientation.y, arrow.pose.orientation.z, arrow.pose.orientation.w = (
            _yaw_quaternion(float(heading)))
        label = _marker(Marker.TEXT_VIEW_FACING, 'waypoint_labels', k, stamp, (0.0, 0.0, text_height),
                        LABEL_COLOR)
        label.pose.position = _point(xyz + (0.0, 0.0, radius + text_height))
        label.text = waypoint_label(k, wp[k], hover[k])
        out.markers += [sphere, arrow, label]
    if len(wp) >= 2:
        legs = _marker(Marker.LINE_STRIP, 'waypoint_legs', 0, stamp, (0.02, 0.0, 0.0), LEG_COLOR)
        legs.points = [_point(xyz) for xyz in enu]
        out.markers.append(legs)
    return out


def desired_markers(position_ned, yaw_ned: float, stamp, radius: float = 0.06) -> MarkerArray:
    """The desired point: a sphere at ``position_ned`` (3,) [m] world NED and an arrow of the desired heading
    ``yaw_ned`` [rad] NED, in ``world`` (ENU)."""
    xyz = frames.ned_to_enu(np.asarray(position_ned, dtype=float))
    sphere = _marker(Marker.SPHERE, 'desired', 0, stamp, (2 * radius,) * 3, DESIRED_COLOR)
    sphere.pose.position = _point(xyz)
    arrow = _marker(Marker.ARROW, 'desired_yaw', 0, stamp, (0.3, 0.03, 0.03), DESIRED_COLOR)
    arrow.pose.position = _point(xyz)
    o = arrow.pose.orientation
    o.x, o.y, o.z, o.w = _yaw_quaternion(frames.yaw_ned_to_enu(float(yaw_ned)))
    return MarkerArray(markers=[sphere, arrow])


def yaw_of_quaternion(q) -> float:
    """Heading [rad] (ZYX yaw) of a quaternion ``(x, y, z, w)``, in the quaternion's world frame."""
    x, y, z, w = (float(c) for c in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def height_colors(z: npt.ArrayLike, z_min: float, z_max: float, alpha: float = 1.0) -> FloatArray:
    """(N, 4) RGBA in [0, 1] of heights ``z`` (N,) [m]: hue from blue (``z_min``) through green and yellow to
    red (``z_max``), as octomap_server's height colouring; heights outside the range take the end colours."""
    span = max(float(z_max) - float(z_min), 1e-9)
    t = np.clip((np.asarray(z, dtype=float) - z_min) / span, 0.0, 1.0)
    hue = (1.0 - t) * (2.0 / 3.0)  # 2/3 = blue, 0 = red
    h6 = hue * 6.0
    sector = np.minimum(np.floor(h6).astype(int), 5)
    f = h6 - sector
    one, rising, falling, zero = np.ones_like(f), f, 1.0 - f, np.zeros_like(f)
    table = [(one, rising, zero), (falling, one, zero), (zero, one, rising),
             (zero, falling, one), (rising, zero, one), (one, zero, falling)]
    rgb = np.empty((len(t), 3))
    for s, (r, g, b) in enumerate(table):
        mask = sector == s
        rgb[mask] = np.column_stack([r[mask], g[mask], b[mask]])
    return np.column_stack([rgb, np.full(len(t), float(alpha))])


def octomap_markers(leaves: OctreeLeaves, stamp, alpha: float = 1.0) -> MarkerArray:
    """The occupied leaves of an octree as cubes coloured by height (:func:`height_colors` over the occupied
    leaves' height range), in ``world`` (ENU): one CUBE_LIST per leaf size (pruned leaves are larger), as
    octomap_server's ``occupied_cells_vis_array``; marker id = the leaf size in finest cells."""
    occupied = leaves.occupied
    centres, sizes = leaves.centres[occupied], leaves.sizes[occupied]
    out = MarkerArray()
    if not len(centres):
        return out
    rgba = height_colors(centres[:, 2], centres[:, 2].min(), centres[:, 2].max(), alpha)
    cells = np.round(sizes / leaves.resolution).astype(int)
    for n in np.unique(cells):
        pick = cells == n
        cubes = _marker(Marker.CUBE_LIST, 'octomap', int(n), stamp, (n * leaves.resolution,) * 3,
                        (1.0, 1.0, 1.0, alpha))
        cubes.points = [Point(x=x, y=y, z=z) for x, y, z in centres[pick].tolist()]
        cubes.colors = [ColorRGBA(r=r, g=g, b=b, a=a) for r, g, b, a in rgba[pick].tolist()]
        out.markers.append(cubes)
    return out
