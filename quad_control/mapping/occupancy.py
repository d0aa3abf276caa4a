"""Occupancy maps in map_server's YAML + PGM format (trinary mode), without ROS.

The grid follows nav_msgs/OccupancyGrid: ``data[row, col]`` with row 0 at the lowest y (the PGM image has its
first row at the top, so rows are flipped on read and write), values -1 (unknown) or 0..100 (occupancy
probability in percent). The map frame is world ENU; ``origin`` is the pose (x, y, yaw) of cell (0, 0)'s
lower-left corner.
"""
import os
from dataclasses import dataclass

import numpy as np
import yaml

OCCUPIED = 100
FREE = 0
UNKNOWN = -1


class MapFormatError(ValueError):
    """A map file is missing, unreadable, or has a missing/invalid field (the message names file and field)."""


@dataclass
class OccupancyMap:
    """A 2D occupancy grid.

    Attributes
    ----------
    data : (H, W) int8, -1 unknown or 0..100; row 0 = lowest y.
    resolution : cell size [m].
    origin : (x, y, yaw) of the lower-left corner of cell (0, 0) in world ENU [m, m, rad].
    """

    data: np.ndarray
    resolution: float
    origin: tuple = (0.0, 0.0, 0.0)

    @property
    def height(self):
        return self.data.shape[0]

    @property
    def width(self):
        return self.data.shape[1]

    def occupied(self, threshold=50):
        """(H, W) bool mask of the cells whose value exceeds ``threshold`` (docs/ROS_API.md, Occupancy maps)."""
        return self.data > threshold

    def cell_of(self, xy):
        """(row, col) integer indices (..., 2) of the cells holding ENU points ``xy`` (..., 2)."""
        xy = np.asarray(xy, dtype=float)
        col = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(int)
        row = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(int)
        return np.stack([row, col], axis=-1)

    def center_of(self, rc):
        """ENU centres (..., 2) of cells ``rc`` (..., 2) given as (row, col)."""
        rc = np.asarray(rc, dtype=float)
        x = self.origin[0] + (rc[..., 1] + 0.5) * self.resolution
        y = self.origin[1] + (rc[..., 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def contains(self, xy):
        """True where ENU points (..., 2) fall inside the grid."""
        rc = self.cell_of(xy)
        return (rc[..., 0] >= 0) & (rc[..., 0] < self.height) & (rc[..., 1] >= 0) & (rc[..., 1] < self.width)


DEFAULT_MAX_CELLS = 25_000_000
"""Largest map accepted by default [cells]: 5000 x 5000, 25 MB as int8 (the arena has 201 x 201). A bigger
image is refused from its header, before its pixels are read or any array is allocated."""

_HEADER_BYTES = 65536
"""A PGM header (magic, width, height, maxval and comments) longer than this is refused as malformed."""


def _read_header(stream, path):
    """(tokens, raw, pos): the header's magic, width, height and maxval, the bytes read, and ``pos`` at the
    whitespace after maxval. Reads at most :data:`_HEADER_BYTES`: the pixels are read after the size check."""
    raw = stream.read(_HEADER_BYTES)
    tokens, pos = [], 0
    while len(tokens) < 4:  # '#' starts a comment in the header
        while pos < len(raw) and raw[pos:pos + 1].isspace():
            pos += 1
        if raw[pos:pos + 1] == b'#':
            pos = raw.find(b'\n', pos) + 1 or len(raw)
            continue
        start = pos
        while pos < len(raw) and not raw[pos:pos + 1].isspace():
            pos += 1
        if start == pos or (pos == len(raw) == _HEADER_BYTES):
            raise MapFormatError(f'{path}: truncated PGM header')
        tokens.append(raw[start:pos])
    return tokens, raw, pos


def read_pgm(path, max_cells=DEFAULT_MAX_CELLS):
    """Read a binary (P5) or ASCII (P2) PGM image into a (rows, cols) float array of 0..255 (row 0 = top).

    Refuses (:class:`MapFormatError`, naming the file and the field) an image of more than ``max_cells``
    pixels from its header, before reading its pixels, and a P2 pixel that is not a number in 0..maxval.
    """
    try:
        with open(path, 'rb') as stream:
            tokens, raw, pos = _read_header(stream, path)
            magic = tokens[0]
            try:
                width, height, maxval = (int(t) for t in tokens[1:])
            except ValueError:
                raise MapFormatError(f'{path}: bad PGM header {tokens}') from None
            if magic not in (b'P5', b'P2') or width <= 0 or height <= 0 or not 0 < maxval < 65536:
                raise MapFormatError(f'{path}: not a PGM image (header {tokens})')
            if width * height > max_cells:
                raise MapFormatError(f'{path}: image size {width} x {height} = {width * height} cells exceeds '
                                     f'the limit of {max_cells} cells (max_cells)')
            dtype = np.uint8 if maxval < 256 else np.dtype('>u2')
            count = width * height
            if magic == b'P5':
                need = count * np.dtype(dtype).itemsize
                body = raw[pos + 1:] + stream.read(max(0, need - len(raw) + pos + 1))
                if len(body) < need:
                    raise MapFormatError(f'{path}: image data shorter than {width} x {height}')
                pixels = np.frombuffer(body, dtype=dtype, count=count)
            else:
                # ASCII: at most about 6 bytes a pixel ('65535 '); more is not a pixel of this image.
                words = (raw[pos:] + stream.read(7 * count)).split()[:count]
                if len(words) < count:
                    raise MapFormatError(f'{path}: image data shorter than {width} x {height}')
                bad = next((w for w in words if not w.isdigit()), None)
                if bad is not None:
                    raise MapFormatError(f'{path}: P2 pixel {bad[:20].decode(errors="replace")!r} is not a number')
                pixels = np.array(words, dtype=np.int64)
                if pixels.max(initial=0) > maxval:
                    raise MapFormatError(f'{path}: P2 pixel {int(pixels.max())} exceeds maxval {maxval}')
    except OSError as err:
        raise MapFormatError(f'{path}: cannot read image: {err}') from None
    return pixels.reshape(height, width).astype(float) / maxval * 255.0


def _field(meta, key, path, kind=float):
    if key not in meta:
        raise MapFormatError(f'{path}: missing field {key!r}')
    try:
        return kind(meta[key])
    except (TypeError, ValueError):
        raise MapFormatError(f'{path}: field {key!r} is not a valid {kind.__name__}: {meta[key]!r}') from None


def load_map(yaml_path, max_cells=DEFAULT_MAX_CELLS):
    """Load a map_server YAML (+ its image) into an :class:`OccupancyMap` (trinary interpretation).

    Raises :class:`MapFormatError` naming the file and the field: a missing or non-numeric field, a resolution
    that is not positive and finite, an origin that is not three finite numbers, ``negate`` other than 0 or 1,
    thresholds outside 0 <= free_thresh <= occupied_thresh <= 1, an image of more than ``max_cells`` pixels
    (refused from its header) or a malformed image.
    """
    try:
        with open(yaml_path) as stream:
            meta = yaml.safe_load(stream)
    except OSError as err:
        raise MapFormatError(f'{yaml_path}: cannot read map file: {err}') from None
    except yaml.YAMLError as err:
        raise MapFormatError(f'{yaml_path}: not valid YAML: {err}') from None
    if not isinstance(meta, dict):
        raise MapFormatError(f'{yaml_path}: expected a mapping of map fields')
    image = _field(meta, 'image', yaml_path, str)
    resolution = _field(meta, 'resolution', yaml_path)
    if not resolution > 0 or not np.isfinite(resolution):
        raise MapFormatError(f'{yaml_path}: field resolution must be positive, got {resolution}')
    origin = meta.get('origin')
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapFormatError(f'{yaml_path}: field origin must be [x, y, yaw], got {origin!r}')
    try:
        origin = tuple(float(v) for v in origin)
    except (TypeError, ValueError):
        raise MapFormatError(f'{yaml_path}: field origin must hold numbers, got {origin!r}') from None
    if not all(np.isfinite(origin)):
        raise MapFormatError(f'{yaml_path}: field origin must be finite, got {list(origin)}')
    if 'negate' not in meta:
        raise MapFormatError(f'{yaml_path}: missing field {"negate"!r}')
    negate = meta['negate']
    if isinstance(negate, bool) or negate not in (0, 1):
        raise MapFormatError(f'{yaml_path}: field negate must be 0 or 1, got {negate!r}')
    occupied_thresh = _field(meta, 'occupied_thresh', yaml_path)
    free_thresh = _field(meta, 'free_thresh', yaml_path)
    mode = meta.get('mode', 'trinary')
    if mode != 'trinary':
        raise MapFormatError(f'{yaml_path}: field mode {mode!r} is not supported (only trinary)')
    if not 0 <= free_thresh <= occupied_thresh <= 1:
        raise MapFormatError(f'{yaml_path}: need 0 <= free_thresh <= occupied_thresh <= 1')
    image_path = image if os.path.isabs(image) else os.path.join(os.path.dirname(yaml_path), image)
    pixels = read_pgm(image_path, max_cells)
    occ = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    data = np.full(pixels.shape, UNKNOWN, dtype=np.int8)
    data[occ > occupied_thresh] = OCCUPIED
    data[occ < free_thresh] = FREE
    return OccupancyMap(data=np.ascontiguousarray(data[::-1]), resolution=resolution, origin=origin)


def save_map(occupancy, basename, occupied_percent=65, free_percent=25):
    """Write ``basename.pgm`` and ``basename.yaml`` as map_saver does (0 occupied, 254 free, 205 unknown).

    The YAML names the image relatively, so the pair can be moved together. Returns the YAML path.
    """
    data = np.asarray(occupancy.data)
    pixels = np.full(data.shape, 205, dtype=np.uint8)
    pixels[(data >= 0) & (data <= free_percent)] = 254
    pixels[data >= occupied_percent] = 0
    folder = os.path.dirname(os.path.abspath(basename))
    os.makedirs(folder, exist_ok=True)
    height, width = pixels.shape
    with open(f'{basename}.pgm', 'wb') as stream:
        stream.write(f'P5\n# quad_control map, {occupancy.resolution:.3f} m/pix\n{width} {height}\n255\n'.encode())
        stream.write(pixels[::-1].tobytes())
    meta = {
        'image': os.path.basename(basename) + '.pgm',
        'resolution': float(occupancy.resolution),
        'origin': [float(v) for v in occupancy.origin],
        'negate': 0,
        'occupied_thresh': 0.65,
        'free_thresh': 0.196,
        'mode': 'trinary',
    }
    with open(f'{basename}.yaml', 'w') as stream:
        yaml.safe_dump(meta, stream, default_flow_style=None, sort_keys=False)
    return f'{basename}.yaml'
