"""Figures of a mission like the report's: the planned path over the map (fig. 2.1), planned vs flown x, y, z
and yaw (figs. 3.3-3.4), position error norm and yaw error (fig. 3.5). Matplotlib with the Agg backend."""
import os

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from quad_control.frames import wrap_angle  # noqa: E402


def plot_path(occupancy, path_ned, waypoints_ned, filename):
    """Fig. 2.1: the planned path (NED, drawn in ENU axes over the map) with the waypoints."""
    fig, ax = plt.subplots(figsize=(7, 7))
    if occupancy is not None:
        h, w = occupancy.data.shape
        x0, y0, _ = occupancy.origin
        r = occupancy.resolution
        img = np.where(occupancy.data > 50, 0.0, np.where(occupancy.data < 0, 0.6, 1.0))
        ax.imshow(img, origin='lower', cmap='gray', vmin=0, vmax=1, extent=(x0, x0 + w * r, y0, y0 + h * r))
    ax.plot(path_ned[:, 1], path_ned[:, 0], 'b-', lw=1.5, label='planned path')
    ax.plot(waypoints_ned[:, 1], waypoints_ned[:, 0], 'ro', label='waypoints')
    # Waypoints above one another (take-off, landing) share one label, e.g. 'A, B'.
    labels = {}
    for k, (xn, ye, _, yaw) in enumerate(waypoints_ned):
        labels.setdefault((round(xn, 1), round(ye, 1)), []).append('ABCDEFGHIJ'[k % 10])
        ax.arrow(ye, xn, 0.6 * np.sin(yaw), 0.6 * np.cos(yaw), head_width=0.15, color='r')
    for (xn, ye), names in labels.items():
        ax.annotate(', '.join(names), (ye, xn), textcoords='offset points', xytext=(6, 6))
    ax.set_xlabel('ENU x = NED y [m]')
    ax.set_ylabel('ENU y = NED x [m]')
    ax.set_title('Planned trajectory')
    ax.set_aspect('equal')
    ax.legend(loc='lower right')
    fig.savefig(filename, dpi=110, bbox_inches='tight')
    plt.close(fig)


def plot_tracking(t, desired, actual, filename, flown_t=None):
    """Figs. 3.3-3.4: planned vs flown x, y, z [m] and yaw [rad] (columns of (N, 4) arrays, NED).

    ``flown_t`` (M,): the times of ``actual`` when they differ from the planned ``t`` (the flown curve goes on
    until the vehicle is at rest after touchdown)."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    labels = ('x [m]', 'y [m]', 'z [m]', 'yaw [rad]')
    flown_t = t if flown_t is None else flown_t
    for k, ax in enumerate(axes.flat):
        ax.plot(t, desired[:, k], 'b-', lw=1.2, label='planned')
        ax.plot(flown_t, actual[:, k], 'r--', lw=1.0, label='flown')
        ax.set_ylabel(labels[k])
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel('time [s]')
    axes[0, 0].legend()
    fig.suptitle('Planned and flown position and yaw (world NED)')
    fig.savefig(filename, dpi=110, bbox_inches='tight')
    plt.close(fig)


def plot_errors(t, desired, actual, takeoff_end, filename):
    """Fig. 3.5: position error norm [m] and yaw error [rad]; the take-off is shaded."""
    err_p = np.linalg.norm(actual[:, :3] - desired[:, :3], axis=1)
    err_yaw = wrap_angle(actual[:, 3] - desired[:, 3])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    a1.plot(t, err_p, 'k-', lw=1.0)
    a1.set_ylabel('position error norm [m]')
    a2.plot(t, err_yaw, 'k-', lw=1.0)
    a2.set_ylabel('yaw error [rad]')
    a2.set_xlabel('time [s]')
    for ax in (a1, a2):
        ax.axvspan(t[0], takeoff_end, color='orange', alpha=0.15, label='take-off')
        ax.grid(True, alpha=0.3)
    a1.legend()
    fig.suptitle('Tracking errors')
    fig.savefig(filename, dpi=110, bbox_inches='tight')
    plt.close(fig)


def plot_touchdown(t, position, filename, window=(-2.0, 1.5), thrust_t=None, thrust=None):
    """The vertical phase around the touchdown: height above the resting height at t = 0 [m], vertical speed
    (up positive) [m/s] and, when given, the thrust command [N] over ``window`` [s] around the first ground
    contact after the take-off (the lowest height reached after the highest point); ``t`` (N,) sorted,
    ``position`` (N, 3) world NED."""
    height = position[0, 2] - position[:, 2]
    top = int(np.argmax(height))
    touch = top + int(np.argmax(height[top:] <= height[top:].min() + 1e-3))
    span = (t >= t[touch] + window[0]) & (t <= t[touch] + window[1])
    rows = 3 if thrust is not None else 2
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.4 * rows), sharex=True)
    axes[0].plot(t[span] - t[touch], height[span], 'k-', lw=1.0)
    axes[0].set_ylabel('height [m]')
    speed = -np.gradient(position[:, 2], t)
    axes[1].plot(t[span] - t[touch], speed[span], 'k-', lw=1.0)
    axes[1].set_ylabel('vertical speed [m/s]')
    if thrust is not None:
        inside = (thrust_t >= t[touch] + window[0]) & (thrust_t <= t[touch] + window[1])
        axes[2].plot(thrust_t[inside] - t[touch], thrust[inside], 'k-', lw=1.0)
        axes[2].set_ylabel('thrust command [N]')
    axes[-1].set_xlabel('time from the ground contact [s]')
    for ax in axes:
        ax.axvline(0.0, color='orange', lw=1.0)
        ax.grid(True, alpha=0.3)
    fig.suptitle('Touchdown')
    fig.savefig(filename, dpi=110, bbox_inches='tight')
    plt.close(fig)


def mission_figures(log, occupancy, path_ned, takeoff_end, folder, end=None, thrust=None):
    """Write the figures of a :class:`FlightLog` into ``folder``; returns their paths. The flown curve of the
    tracking figure runs until ``end`` [s] (the evaluation's end: at rest after motors off; default the last
    desired point); ``thrust`` (times (K,) [s], commands (K,) [N]) adds the thrust to the touchdown figure."""
    os.makedirs(folder, exist_ok=True)
    files = [os.path.join(folder, n) for n in ('path.png', 'tracking.png', 'errors.png')]
    plot_path(occupancy, path_ned, log.waypoints, files[0])
    order = np.argsort(log.odom_t)
    odom_t = log.odom_t[order]
    t = log.desired_t[(log.desired_t >= odom_t[0]) & (log.desired_t <= odom_t[-1])]
    inside = np.isin(log.desired_t, t)
    desired = np.column_stack([log.desired_position[inside], log.desired_yaw[inside]])
    yaw = np.unwrap(log.odom_yaw[order])
    actual = np.column_stack([np.interp(t, odom_t, log.odom_position[order, i]) for i in range(3)]
                             + [wrap_angle(np.interp(t, odom_t, yaw))])
    t0 = t[0] if t.size else 0.0
    last = t[-1] if end is None or not np.isfinite(end) else max(end, t[-1] if t.size else end)
    span = (odom_t >= t0) & (odom_t <= last)
    flown = np.column_stack([log.odom_position[order][span], wrap_angle(yaw[span])])
    plot_tracking(t - t0, desired, flown, files[1], flown_t=odom_t[span] - t0)
    plot_errors(t - t0, desired, actual, takeoff_end - t0, files[2])
    files.append(os.path.join(folder, 'touchdown.png'))
    thrust_t, thrust_n = thrust if thrust is not None else (None, None)
    plot_touchdown(odom_t, log.odom_position[order], files[3], thrust_t=thrust_t, thrust=thrust_n)
    return files
