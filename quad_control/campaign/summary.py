"""The campaign's summary (Markdown): success rate with its Wilson 95% interval, the same and the main errors
by wind speed and by model scale, by what the airframe's landing feet allow, error percentiles, failure reasons,
and the worst flights with the command that replays each through main.launch."""
from __future__ import annotations

import math
from collections import Counter

import numpy as np

Z95 = 1.959963984540054
"""The standard normal's 97.5% quantile."""
PERCENTILES = (50, 90, 95, 99, 100)
ERROR_COLUMNS = (('max_error_after_takeoff', 'max position error after take-off', 'cm', 100.0),
                 ('rms_error_after_takeoff', 'RMS position error after take-off', 'cm', 100.0),
                 ('max_error', 'max position error, take-off included', 'cm', 100.0),
                 ('max_yaw_error_after_takeoff', 'max yaw error after take-off', 'rad', 1.0),
                 ('landing_error', 'landing error at rest (3D)', 'cm', 100.0),
                 ('touchdown_speed', 'touchdown speed', 'm/s', 1.0))

BINNED = (('wind_speed', 'wind speed', 'N', 0.5), ('model_scale', 'model scale', '', 0.1))
"""The sampled conditions the summary breaks down: column, label, unit, bin width."""
BINNED_ERRORS = (('max_error', 'max error, take-off included', 'cm', 100.0),
                 ('landing_error_horizontal', 'landing error at rest, horizontal', 'cm', 100.0),
                 ('touchdown_speed', 'touchdown speed', 'm/s', 1.0))
"""The errors shown per bin (median / p90): where a design fails along a condition, not only how often."""


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95% for the default z); (0, 1) when n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def _column(rows: list[dict], name: str) -> np.ndarray:
    return np.array([row[name] for row in rows], dtype=float)


def percentiles(values: np.ndarray) -> list[float]:
    """The :data:`PERCENTILES` of the finite values (NaN when there are none)."""
    finite = values[np.isfinite(values)]
    return [float(np.percentile(finite, q)) for q in PERCENTILES] if finite.size else [math.nan] * len(PERCENTILES)


def reason_codes(rows: list[dict]) -> Counter:
    """How many flights failed for each reason code (the text before the colon; 'plan' for a failed plan)."""
    counts: Counter = Counter()
    for row in rows:
        if row['completed']:
            continue
        codes = {part.split(':', 1)[0].strip() for part in row['reasons'].split('; ') if part.strip()}
        counts.update(codes or {'unknown'})
    return counts


def worst(rows: list[dict], count: int = 5) -> list[dict]:
    """The ``count`` worst flights: not completed first, then by max error after take-off (NaN worst)."""
    def badness(row: dict) -> tuple:
        error = row['max_error_after_takeoff']
        return (bool(row['completed']), -(error if np.isfinite(error) else math.inf))
    return sorted(rows, key=badness)[:count]


def bin_edges(values: np.ndarray, width: float) -> np.ndarray:
    """The lower edge of each value's bin ``[k width, (k + 1) width)``; a value within 1e-9 of an edge counts
    as on it (0.7 / 0.1 is 6.9999999999999991 in floating point, and 0.7 belongs to [0.7, 0.8))."""
    return np.floor(values / width + 1e-9) * width


def _median_p90(values: np.ndarray) -> str:
    finite = values[np.isfinite(values)]
    if not finite.size:
        return '-'
    return f'{np.percentile(finite, 50):.3g} / {np.percentile(finite, 90):.3g}'


def binned_lines(rows: list[dict], column: str, label: str, unit: str, width: float) -> list[str]:
    """A table of the flights by bins of ``width`` of ``column``: flights, completed, success with its Wilson
    interval, and the median / p90 of :data:`BINNED_ERRORS`; empty when the flights fill fewer than two bins
    (a condition the spec holds constant)."""
    values = _column(rows, column)
    edges = bin_edges(values, width)
    present = sorted(set(edges[np.isfinite(edges)].tolist()))
    if len(present) < 2:
        return []
    name = f'{label} [{unit}]' if unit else label
    lines = ['', f'By {label} (median / p90 of the flights that flew):', '',
             f'| {name} | n | completed | success | Wilson 95% | '
             + ' | '.join(f'{text} [{u}]' for _, text, u, _ in BINNED_ERRORS) + ' |',
             '|---|---|---|---|---|' + '---|' * len(BINNED_ERRORS)]
    for edge in present:
        group = [r for r, e in zip(rows, edges, strict=True) if e == edge]
        errors = [_median_p90(_column(group, c) * scale) for c, _, _, scale in BINNED_ERRORS]
        lines.append(_rate_line(f'{edge:.3g}-{edge + width:.3g}', group) + ' ' + ' | '.join(errors) + ' |')
    return lines


def ground_lines(rows: list[dict], weakest: float, strongest: float) -> list[str]:
    """The success rate of the flights whose wind the airframe meets on its feet from any side (at most
    ``weakest`` [N]), from some sides only (up to ``strongest``), and from none (quad_control.ground: beyond
    the hover tilt at which a rotor disc reaches below the feet, a take-off or a landing may touch the floor
    with a rotor first); empty when every flight is in one group."""
    wind = _column(rows, 'wind_speed')
    groups = [(f'at most {weakest:.2f} N: on its feet from any side', wind <= weakest),
              (f'{weakest:.2f}-{strongest:.2f} N: from some sides only', (wind > weakest) & (wind <= strongest)),
              (f'above {strongest:.2f} N: a rotor may touch first from any side', wind > strongest)]
    if sum(bool(mask.any()) for _, mask in groups) < 2:
        return []
    lines = ['', 'By what the landing feet allow (the wind\'s hover tilt against the tilt at which a rotor disc '
                 'reaches below the feet, bench/bench_ground_geometry.py):', '',
             '| horizontal wind | n | completed | success | Wilson 95% |', '|---|---|---|---|---|']
    return lines + [_rate_line(label, [r for r, m in zip(rows, mask, strict=True) if m])
                    for label, mask in groups if mask.any()]


def _rate_line(label: str, rows: list[dict]) -> str:
    n = len(rows)
    ok = sum(bool(r['completed']) for r in rows)
    lo, hi = wilson_interval(ok, n)
    return f'| {label} | {n} | {ok} | {100 * ok / n:.1f}% | {100 * lo:.1f}-{100 * hi:.1f}% |' if n else ''


def summary_markdown(rows: list[dict], title: str = 'Campaign', worst_count: int = 5,
                     ground_winds: tuple[float, float] | None = None) -> str:
    """The summary as Markdown (also what the campaign tool prints); ``ground_winds``: the airframe's weakest and
    strongest side's wind limit [N] (:func:`ground_lines`)."""
    n = len(rows)
    lines = [f'# {title}', '', f'{n} flights.', '',
             '| flights | n | completed | success | Wilson 95% |', '|---|---|---|---|---|', _rate_line('all', rows)]
    for key in ('controller', 'world'):
        for value in sorted({r[key] for r in rows}):
            lines.append(_rate_line(f'{key} = {value}', [r for r in rows if r[key] == value]))
    for column, label, unit, width in BINNED:
        lines += binned_lines(rows, column, label, unit, width)
    if ground_winds is not None:
        lines += ground_lines(rows, *ground_winds)
    flown = [r for r in rows if np.isfinite(r['max_error'])]
    lines += ['', f'Errors over the {len(flown)} flights that flew (percentiles):', '',
              '| figure | unit | ' + ' | '.join(f'p{q}' if q < 100 else 'max' for q in PERCENTILES) + ' |',
              '|---|---|' + '---|' * len(PERCENTILES)]
    for name, label, unit, scale in ERROR_COLUMNS:
        values = percentiles(_column(flown, name) * scale) if flown else [math.nan] * len(PERCENTILES)
        lines.append(f'| {label} | {unit} | ' + ' | '.join(f'{v:.3g}' for v in values) + ' |')
    counts = reason_codes(rows)
    if counts:
        lines += ['', 'Why flights were not completed (a flight may have several reasons):', '']
        lines += [f'- {code}: {count}' for code, count in counts.most_common()]
    wall = _column(rows, 'wall_s')
    sim = _column(rows, 'sim_duration')
    if np.isfinite(wall).any():
        lines += ['', f'Wall time per flight: median {np.nanmedian(wall):.1f} s; simulated '
                      f'{np.nansum(sim):.0f} s in {np.nansum(wall):.0f} s of worker time '
                      f'({np.nansum(sim) / np.nansum(wall):.2f}x real time per worker).']
    lines += ['', f'## The {min(worst_count, n)} worst flights', '']
    for row in worst(rows, worst_count):
        lines += [f'- flight {row["flight"]} ({row["controller"]}, world {row["world"]}, model_scale '
                  f'{row["model_scale"]:.3f}, wind ({row["wind_x"]:.2f}, {row["wind_y"]:.2f}, {row["wind_z"]:.2f}) N'
                  f'): {"completed" if row["completed"] else "NOT completed"}, max error after take-off '
                  f'{100 * row["max_error_after_takeoff"]:.2f} cm, landing {100 * row["landing_error"]:.2f} cm'
                  + (f'; {row["reasons"]}' if row['reasons'] else ''),
                  f'  `{row["replay"]}`' if row['replay'] else '  (no replay: the flight did not start)']
    return '\n'.join(line for line in lines if line is not None) + '\n'
