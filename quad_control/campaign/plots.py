"""The campaign's figures (matplotlib, Agg): error histograms, error against wind speed and model error, the
worst flights' paths over their maps. Positions in world ENU [m]."""
from __future__ import annotations

import json
import os

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quad_control.campaign.summary import worst  # noqa: E402
from quad_control.mapping.occupancy import load_map  # noqa: E402
from quad_control.planning.mission import load_mission  # noqa: E402


def _by_controller(rows: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for row in rows:
        out.setdefault(row['controller'], []).append(row)
    return out


def _values(rows: list[dict], name: str, scale: float = 1.0) -> np.ndarray:
    v = np.array([row[name] for row in rows], dtype=float) * scale
    return v[np.isfinite(v)]


def error_histograms(rows: list[dict], path: str) -> str:
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, (name, label) in zip(axes, (('max_error_after_takeoff', 'max error after take-off [cm]'),
                                        ('rms_error_after_takeoff', 'RMS error after take-off [cm]'),
                                        ('landing_error', 'landing error at rest [cm]')), strict=True):
        groups = _by_controller(rows)
        data = [_values(group, name, 100.0) for group in groups.values()]
        if any(d.size for d in data):
            ax.hist([d for d in data], bins=20, label=list(groups), stacked=False)
        ax.set_xlabel(label)
        ax.set_ylabel('flights')
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def error_vs_conditions(rows: list[dict], path: str) -> str:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, (name, label) in zip(axes, (('wind_speed', 'wind force [N]'),
                                        ('model_scale', "controller's model mass and inertia / the truth's")),
                                 strict=True):
        for controller, group in sorted(_by_controller(rows).items()):
            x = np.array([r[name] for r in group], dtype=float)
            y = np.array([r['max_error_after_takeoff'] for r in group], dtype=float) * 100.0
            ok = np.array([bool(r['completed']) for r in group])
            points = ax.scatter(x[ok], y[ok], s=14, label=f'{controller} completed')
            ax.scatter(x[~ok], np.where(np.isfinite(y[~ok]), y[~ok], 0.0), s=30, marker='x',
                       color=points.get_facecolor()[0] if ok.any() else None, label=f'{controller} not completed')
        ax.set_xlabel(label)
        ax.set_ylabel('max error after take-off [cm]')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def worst_paths(rows: list[dict], path: str, count: int = 4) -> str:
    chosen = [r for r in worst(rows, count) if r['path_enu'] and r['map_file']]
    fig, axes = plt.subplots(1, max(len(chosen), 1), figsize=(4.2 * max(len(chosen), 1), 4.4), squeeze=False)
    for ax, row in zip(axes[0], chosen, strict=False):
        occupancy = load_map(row['map_file'])
        h, w = occupancy.data.shape
        x0, y0 = occupancy.origin[0], occupancy.origin[1]
        extent = (x0, x0 + w * occupancy.resolution, y0, y0 + h * occupancy.resolution)
        ax.imshow(occupancy.occupied(), origin='lower', extent=extent, cmap='Greys', interpolation='nearest')
        xy = np.array(json.loads(row['path_enu']), dtype=float).reshape(-1, 2)
        ax.plot(xy[:, 0], xy[:, 1], lw=1.2, color='tab:red')
        if os.path.isfile(row['mission']):
            waypoints, _ = load_mission(row['mission'])
            ax.plot(waypoints[:, 1], waypoints[:, 0], 'o', ms=4, color='tab:blue')
        ax.set_title(f'flight {row["flight"]} {row["controller"]}\n'
                     f'{"completed" if row["completed"] else "NOT completed"}, '
                     f'{100 * row["max_error_after_takeoff"]:.1f} cm', fontsize=8)
        ax.set_xlabel('x ENU [m]')
        ax.set_ylabel('y ENU [m]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(rows: list[dict], folder: str) -> list[str]:
    """errors.png, error_vs_conditions.png and worst_paths.png in ``folder``; returns their paths."""
    return [error_histograms(rows, os.path.join(folder, 'errors.png')),
            error_vs_conditions(rows, os.path.join(folder, 'error_vs_conditions.png')),
            worst_paths(rows, os.path.join(folder, 'worst_paths.png'))]
