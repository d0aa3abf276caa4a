"""``campaign``: fly a Monte-Carlo campaign of missions on Dask and report on it.

    campaign CAMPAIGN.yaml [--flights N] [--scheduler ADDRESS] [--workers W] [--out DIR] [--ros]

Writes DIR/flights.parquet and flights.csv (one row per flight), summary.md (also printed) and the figures
errors.png, error_vs_conditions.png, worst_paths.png; the random layouts' worlds and maps in DIR/worlds/.
Progress (flights done, rate, ETA) goes to stderr. Run again with the same DIR to resume. Exit status 0 when
the campaign ran (whatever its flights' outcomes), 2 on a bad spec or argument, 1 when it cannot run.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

from quad_control.campaign.spec import SpecError, load_spec


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='campaign', description=__doc__.split('\n')[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split('\n', 2)[2])
    parser.add_argument('spec', help='campaign YAML (config/campaigns/smoke.yaml, robustness.yaml)')
    parser.add_argument('--flights', type=int, help="number of flights (default: the spec's)")
    parser.add_argument('--scheduler', help='address of an existing Dask scheduler (default: a LocalCluster)')
    parser.add_argument('--workers', type=int, help='LocalCluster worker processes (default: the CPU count)')
    parser.add_argument('--out', help='output folder (default: results/campaign-<spec name>)')
    parser.add_argument('--ros', action='store_true', help='fly each flight through main.launch on a private '
                                                           'master instead of in-process')
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    from quad_control.campaign.runner import CampaignError, run_campaign
    try:
        spec = load_spec(args.spec)
    except SpecError as err:
        print(f'campaign: {err}', file=sys.stderr)
        return 2
    for name in ('flights', 'workers'):
        value = getattr(args, name)
        if value is not None and value < 1:
            print(f'campaign: --{name} must be >= 1, got {value}', file=sys.stderr)
            return 2
    out = os.path.abspath(args.out or os.path.join('results', 'campaign-' + os.path.splitext(
        os.path.basename(args.spec))[0]))

    def progress(p):
        if not args.quiet:
            print(p.line(), file=sys.stderr, flush=True)

    start = time.monotonic()
    try:
        rows = run_campaign(spec, out, flights=args.flights, scheduler=args.scheduler, workers=args.workers,
                            ros=args.ros, progress=progress)
    except CampaignError as err:
        print(f'campaign: {err}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f'campaign: interrupted; the rows written so far are in {out}: run the same command to resume',
              file=sys.stderr)
        return 130
    from quad_control.campaign.plots import write_figures
    from quad_control import ground
    from quad_control.campaign.summary import summary_markdown
    from quad_control.vehicle import load_vehicle
    winds = ground.limits(load_vehicle(), ground.WARNING_DIRECTIONS)[1]
    text = summary_markdown(rows, title=f'Campaign {os.path.basename(args.spec)} (seed {spec.seed})',
                            ground_winds=(float(winds.min()), float(winds.max())))
    with open(os.path.join(out, 'summary.md'), 'w') as stream:
        stream.write(text)
    write_figures(rows, out)
    print(text)
    print(f'campaign: {len(rows)} rows in {out} ({time.monotonic() - start:.0f} s)', file=sys.stderr)
    return 0
