#!/usr/bin/env python3
"""fixMap.py W: normalise worlds/maps/W.yaml (image path relative, origin yaw 0), as the report's script did.

Usage: ``fixMap.py <world_name | path/to/map.yaml>``. Idempotent: a second run changes nothing. Exits 1 with a
message (file untouched) if the YAML or its image is missing or malformed.
"""
import argparse
import os
import sys

try:
    from quad_control.mapping.fixmap import fix_map
except ImportError:  # run as `python fixMap.py W` from a source checkout, as the report does
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    from quad_control.mapping.fixmap import fix_map


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('world', help='world name (worlds/maps/<world>.yaml) or path to a map YAML')
    args = parser.parse_args(argv)
    try:
        fix_map(args.world, log=print)
    except ValueError as err:
        print(f'fixMap.py: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
