"""The campaign's table: one row per flight, written as Parquet (pyarrow) and CSV, read back to resume.

Both files are rewritten whole after each finished flight (a few hundred rows: milliseconds), to a temporary
file renamed over the old one, so an interrupted campaign leaves the rows of every flight that finished.
The CSV leaves out the flown path (``path_enu``, a JSON list of ENU (x, y) at 10 Hz), which the Parquet keeps.
"""
from __future__ import annotations

import math
import os

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from quad_control.campaign.flight import RESULT_COLUMNS

PARAM_TYPES = {
    'flight': pa.int64(), 'seed': pa.int64(), 'world': pa.string(), 'layout_index': pa.int64(),
    'layout': pa.string(), 'mission': pa.string(), 'controller': pa.string(), 'model_scale': pa.float64(),
    'wind_speed': pa.float64(), 'wind_direction_deg': pa.float64(), 'wind_x': pa.float64(),
    'wind_y': pa.float64(), 'wind_z': pa.float64(), 'motor_time_constant_scale': pa.float64(),
    'gains': pa.string(), 'planner': pa.string()}


def _type(default: object) -> pa.DataType:
    if isinstance(default, bool):
        return pa.bool_()
    if isinstance(default, int):
        return pa.int64()
    if isinstance(default, float):
        return pa.float64()
    return pa.string()


SCHEMA = pa.schema([(name, t) for name, t in PARAM_TYPES.items()]
                   + [(name, _type(default)) for name, default in RESULT_COLUMNS.items()])
"""Column names and types of flights.parquet, in order."""
WALL_COLUMNS = ('wall_s', 'real_time_factor')
"""The columns that depend on the machine (everything else is the same for the same spec and seed)."""
CSV_DROP = ('path_enu',)


def to_table(rows: list[dict]) -> pa.Table:
    """The rows, sorted by flight, as a pyarrow Table of :data:`SCHEMA` (a missing or extra key raises)."""
    rows = sorted(rows, key=lambda r: r['flight'])
    for row in rows:
        if set(row) != set(SCHEMA.names):
            raise ValueError(f'flight {row.get("flight")}: columns {sorted(set(row) ^ set(SCHEMA.names))} differ')
    return pa.Table.from_pylist(rows, schema=SCHEMA)


def write_table(rows: list[dict], folder: str) -> tuple[str, str]:
    """Write ``folder``/flights.parquet and flights.csv atomically; returns their paths."""
    table = to_table(rows)
    parquet, csv = os.path.join(folder, 'flights.parquet'), os.path.join(folder, 'flights.csv')
    pq.write_table(table, parquet + '.tmp')
    os.replace(parquet + '.tmp', parquet)
    pa_csv.write_csv(table.drop_columns(list(CSV_DROP)), csv + '.tmp')
    os.replace(csv + '.tmp', csv)
    return parquet, csv


def read_rows(folder: str) -> list[dict]:
    """The rows already written in ``folder`` (none when there is no flights.parquet yet)."""
    path = os.path.join(folder, 'flights.parquet')
    if not os.path.isfile(path):
        return []
    table = pq.read_table(path)
    if table.schema.names != SCHEMA.names:
        raise ValueError(f'{path}: its columns are not those of this version of the campaign tool; '
                         f'use another --out')
    return table.to_pylist()


def same_outcome(a: list[dict], b: list[dict], tolerance: float = 0.0,
                 folders: tuple[str, str] = ('', '')) -> list[str]:
    """Differences between two tables but the wall-time columns (empty when they agree): 'flight k: column'.
    Paths under ``folders[0]`` in ``a`` compare equal to the same paths under ``folders[1]`` in ``b``."""
    differences = []
    if [r['flight'] for r in a] != [r['flight'] for r in b]:
        return ['the flights differ']
    for ra, rb in zip(a, b, strict=True):
        for name in SCHEMA.names:
            if name in WALL_COLUMNS:
                continue
            va, vb = ra[name], rb[name]
            if isinstance(va, str) and isinstance(vb, str) and folders[0]:
                va, vb = va.replace(folders[0], '<out>'), vb.replace(folders[1], '<out>')
            if isinstance(va, float) and isinstance(vb, float):
                if (math.isnan(va) and math.isnan(vb)) or abs(va - vb) <= tolerance:
                    continue
            elif va == vb:
                continue
            differences.append(f'flight {ra["flight"]}: {name} {va!r} != {vb!r}')
    return differences
