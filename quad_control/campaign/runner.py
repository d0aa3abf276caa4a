"""Running a campaign on Dask's distributed scheduler: a LocalCluster of worker processes by default (PyBullet
is not thread-safe: one thread per worker process), or an existing cluster given its scheduler address.

Each flight is one task (:func:`quad_control.campaign.flight.run_flight`, or the ROS graph's
:func:`quad_control.campaign.ros_flight.run_flight_ros` with ``ros=True``); its row is written as soon as it
comes back (:mod:`quad_control.campaign.table`), so an interrupted campaign resumes from the rows already
written: the flights whose rows exist are not flown again. ``campaign.json`` in the output folder records the
spec and seed, and a resume with another spec is refused. A task whose worker dies (a crash in C code) comes
back as a failed row too.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

from quad_control.campaign.flight import RESULT_COLUMNS, run_flight
from quad_control.campaign.spec import CampaignSpec, FlightParams, sample
from quad_control.campaign.table import read_rows, write_table


class CampaignError(RuntimeError):
    """The campaign cannot run (a bad output folder, a resume with another spec, no scheduler)."""


@dataclass
class Progress:
    """What the progress callback receives after each flight."""

    done: int
    total: int
    failed: int
    elapsed: float
    flight: int

    @property
    def rate(self) -> float:
        """Flights per hour so far (this run's, resumed rows excluded)."""
        return 3600.0 * self.fresh / self.elapsed if self.elapsed > 0 else 0.0

    fresh: int = 0

    @property
    def eta(self) -> float:
        """Seconds left at the current rate (inf before the first flight)."""
        return (self.total - self.done) * self.elapsed / self.fresh if self.fresh else float('inf')

    def line(self) -> str:
        eta = f'{self.eta / 60:.1f} min' if self.eta != float('inf') else '?'
        return (f'campaign: {self.done}/{self.total} flights ({self.failed} not completed), '
                f'{self.rate:.0f} flights/h, ETA {eta} (flight {self.flight} done)')


def _identity(spec: CampaignSpec, flights: int, ros: bool) -> dict:
    if spec.source:
        with open(spec.source) as stream:
            text = stream.read()
    else:
        text = repr(spec)
    return {'spec': text, 'seed': spec.seed, 'flights': flights, 'ros': ros}


def _check_resume(out: str, identity: dict) -> None:
    path = os.path.join(out, 'campaign.json')
    if os.path.isfile(path):
        with open(path) as stream:
            previous = json.load(stream)
        for key in ('spec', 'seed', 'ros'):
            if previous.get(key) != identity[key]:
                raise CampaignError(f'{out} holds a campaign with another {key}: use another --out (or remove it)')
    with open(path + '.tmp', 'w') as stream:
        json.dump(identity, stream, indent=1)
    os.replace(path + '.tmp', path)


def _failed_row(params: FlightParams, reason: str) -> dict:
    from quad_control.campaign.flight import _row_params
    return {**_row_params(params), **RESULT_COLUMNS, 'error': reason, 'reasons': reason}


def make_client(scheduler: str | None = None, workers: int | None = None):
    """A dask.distributed Client: of ``scheduler`` (an address such as tcp://host:8786), or of a new
    LocalCluster on the loopback with ``workers`` processes (default: the CPU count) of one thread each."""
    from distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout=30)
        except OSError as err:
            raise CampaignError(f'cannot reach the Dask scheduler {scheduler}: {err}') from None
    # On the loopback, as the package's ROS graphs are: the scheduler, its HTTP server (a free port) and the
    # workers have no authentication.
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           host='127.0.0.1', dashboard_address='127.0.0.1:0', silence_logs=40)
    return Client(cluster)


def run_campaign(spec: CampaignSpec, out: str, flights: int | None = None, scheduler: str | None = None,
                 workers: int | None = None, ros: bool = False,
                 progress: Callable[[Progress], None] | None = None, client=None) -> list[dict]:
    """Fly the campaign's flights not yet in ``out``; returns every row (sorted by flight).

    ``flights`` overrides the spec's count (flights 0..flights-1: a larger count extends a campaign, as the
    draws do not depend on the count). ``client``: an existing dask Client (else one is made and closed).
    """
    total = flights or spec.flights
    if total < 1:
        raise CampaignError(f'--flights must be >= 1, got {total}')
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as err:
        raise CampaignError(f'cannot create the output folder {out}: {err}') from None
    _check_resume(out, _identity(spec, total, ros))
    rows = {row['flight']: row for row in read_rows(out) if row['flight'] < total}
    pending = [sample(spec, k) for k in range(total) if k not in rows]
    if not pending:
        return [rows[k] for k in sorted(rows)]
    task: Callable[[FlightParams, str], dict]
    if ros:
        from quad_control.campaign.ros_flight import run_flight_ros
        task = run_flight_ros
    else:
        task = run_flight
    own = client is None
    if own:
        client = make_client(scheduler, workers)
    start = time.monotonic()
    failed = sum(1 for row in rows.values() if not row['completed'])
    try:
        from distributed import as_completed
        # Task keys name the campaign (its folder and spec): two campaigns on one scheduler must not share them.
        token = hashlib.sha1(json.dumps([out, _identity(spec, total, ros)]).encode()).hexdigest()[:12]
        futures = {client.submit(task, params, out, key=f'flight-{params.flight}-{token}', pure=False): params
                   for params in pending}
        for fresh, future in enumerate(as_completed(futures), start=1):
            params = futures[future]
            try:
                row = future.result()
            except Exception as err:  # the worker died or the task could not run: a failed row
                row = _failed_row(params, f'worker: {type(err).__name__}: {err}')
            rows[params.flight] = row
            failed += not row['completed']
            write_table(list(rows.values()), out)
            if progress is not None:
                progress(Progress(len(rows), total, failed, time.monotonic() - start, params.flight, fresh))
    finally:
        if own:
            cluster = getattr(client, 'cluster', None)
            client.close()
            if cluster is not None:
                cluster.close()
    return [rows[k] for k in sorted(rows)]
