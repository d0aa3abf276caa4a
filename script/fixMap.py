#!/usr/bin/env python3
"""fixMap.py W: normalise worlds/maps/W.yaml (image path relative, origin yaw 0), as the report's script did.

Usage: ``fixMap.py <world_name | path/to/map.yaml>``. Idempotent. Exits 1 with a message (file untouched) if the
YAML or its image is missing or malformed. Needs no ROS master.
"""
import os
import sys

try:
    from quad_control.mapping.fixmap import main
except ImportError:  # run as `python fixMap.py W` from a source checkout, as the report does
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    from quad_control.mapping.fixmap import main

if __name__ == '__main__':
    sys.exit(main())
