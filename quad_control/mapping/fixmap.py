"""Normalisation of a map_server YAML after map saving (``fixMap.py``, report section 1.3.1).

map_saver writes the image path as it was given (often absolute, so the map breaks when the package moves)
and the origin of the grid it received, whose third value octomap_server's projection did not set to the zero
yaw the planner assumes. The report's script rewrote the YAML so the map integrates with the system; here:
the image is named relative to the YAML's folder and the origin becomes ``[x, y, 0.0]``; every other field is
kept. Running it again changes nothing (the output is the fixed point), and a file already normal is not
rewritten at all.
"""
import math
import os
import tempfile
from collections.abc import Callable
from typing import Any

import yaml

from quad_control import PACKAGE_DIR
from quad_control.mapping.occupancy import MapFormatError

MAPS_DIR = os.path.join(PACKAGE_DIR, 'worlds', 'maps')


def map_yaml_path(world_or_path: str) -> str:
    """worlds/maps/<W>.yaml for a world name, or the given path to a .yaml."""
    if world_or_path.endswith(('.yaml', '.yml')) or os.sep in world_or_path:
        return world_or_path
    return os.path.join(MAPS_DIR, f'{world_or_path}.yaml')


def _load(path: str) -> tuple[str, dict[str, Any]]:
    try:
        with open(path) as stream:
            text = stream.read()
    except OSError as err:
        raise MapFormatError(f'{path}: cannot read map file: {err}') from None
    try:
        meta = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise MapFormatError(f'{path}: not valid YAML: {err}') from None
    if not isinstance(meta, dict):
        raise MapFormatError(f'{path}: expected a mapping of map fields')
    return text, meta


def _relative_image(image: Any, folder: str, path: str) -> str:
    """The image named relative to the YAML's ``folder``; it must exist there."""
    if not isinstance(image, str) or not image.strip():
        raise MapFormatError(f'{path}: field image must name the map image, got {image!r}')
    candidates = [image if os.path.isabs(image) else os.path.join(folder, image)]
    if os.path.isabs(image):  # a map folder moved with its image: the image sits beside the YAML
        candidates.append(os.path.join(folder, os.path.basename(image)))
    for candidate in candidates:
        if os.path.isfile(candidate):
            return os.path.relpath(candidate, folder)
    raise MapFormatError(f'{path}: field image {image!r} names no file (looked for {candidates})')


def _zero_yaw_origin(origin: Any, path: str) -> list[float]:
    """``[x, y, 0.0]`` from an origin of 2 or 3 numbers with finite x, y."""
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
        raise MapFormatError(f'{path}: field origin must be [x, y, yaw], got {origin!r}')
    try:
        x, y = float(origin[0]), float(origin[1])
    except (TypeError, ValueError):
        raise MapFormatError(f'{path}: field origin must hold numbers, got {origin!r}') from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MapFormatError(f'{path}: field origin must have finite x and y, got {origin!r}')
    return [x, y, 0.0]


def normalised_map_yaml(path: str) -> tuple[str, str]:
    """(current text, normalised text) of the map YAML at ``path``; raises :class:`MapFormatError`."""
    text, meta = _load(path)
    for field in ('image', 'resolution', 'origin'):
        if field not in meta:
            raise MapFormatError(f'{path}: missing field {field!r}')
    folder = os.path.dirname(os.path.abspath(path))
    fixed = dict(meta)
    fixed['image'] = _relative_image(meta['image'], folder, path)
    fixed['origin'] = _zero_yaw_origin(meta['origin'], path)
    # The layout of quad_control's map saver, so that a map it wrote is already a fixed point.
    return text, yaml.safe_dump(fixed, default_flow_style=None, sort_keys=False)


def fix_map(world_or_path: str, log: Callable[[str], None] | None = None) -> bool:
    """Normalise the map YAML of a world (name) or at a path, in place and atomically.

    Returns True if the file changed, False if it was already normal (then it is not touched).
    """
    log = log or (lambda message: None)
    path = map_yaml_path(world_or_path)
    text, fixed = normalised_map_yaml(path)
    if fixed == text:
        log(f'{path} is already normalised')
        return False
    handle, temp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), prefix='.', suffix='.yaml.tmp')
    try:
        with os.fdopen(handle, 'w') as stream:
            stream.write(fixed)
        os.chmod(temp, os.stat(path).st_mode & 0o777)
        os.replace(temp, path)
    finally:
        if os.path.exists(temp):
            os.remove(temp)
    log(f'{path}: image path made relative, origin yaw set to 0')
    return True


def main(argv: list[str] | None = None) -> int:
    """``fixMap.py <world_name | path/to/map.yaml>``: exit 0 when the YAML is normal, 1 with one message (file
    untouched) if the YAML or its image is missing or malformed."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog='fixMap.py', description='Normalise worlds/maps/W.yaml (image path '
                                     'relative, origin yaw 0), as the report\'s script did.')
    parser.add_argument('world', help='world name (worlds/maps/<world>.yaml) or path to a map YAML')
    args = parser.parse_args(argv)
    try:
        fix_map(args.world, log=print)
    except ValueError as err:
        print(f'fixMap.py: {err}', file=sys.stderr)
        return 1
    return 0
