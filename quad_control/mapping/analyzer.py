"""MapAnalyzer (section 1.2.1; docs/ROS_API.md, Obstacles): connected occupied regions, the outer wall first.

The report scans the map "from the top-left corner to the bottom-right one, and the first obstacle detected is
identified as the outer wall". "Top-left" is the corner of the map *image* (the PGM as map_server reads it and
RViz shows it): the image's first row is the grid's highest-y row (nav_msgs/OccupancyGrid keeps row 0 at the
lowest y). So the scan order is: grid rows from the last (highest y, north in ENU) to the first, each row from
column 0 (lowest x, west) eastwards. In the arena this meets the north wall first, which is joined to the west
and east walls into one U-shaped region: one wall plus three pillars.

Regions are 8-connected: cells touching at a corner belong to the same obstacle, because the UAV cannot pass
between them either.
"""
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from quad_control.mapping.occupancy import OccupancyMap
from quad_control.types import AnyArray

OCCUPIED_THRESHOLD = 50
"""A cell is occupied when its value exceeds this (docs/ROS_API.md, Obstacles, as map_server's trinary 100 vs 0/-1)."""


@dataclass
class Obstacle:
    """One connected occupied region.

    Attributes
    ----------
    label : int
        Its value in :attr:`MapAnalysis.labels` (1 = first met by the scan).
    is_wall : bool
        True for the outer wall (the first region met), which has the range of influence etaWall.
    cells : int
        Number of occupied cells.
    rows, cols : slice
        Bounding box in the grid (row 0 = lowest y).
    """

    label: int
    is_wall: bool
    cells: int
    rows: slice
    cols: slice


@dataclass
class MapAnalysis:
    """Result of :meth:`MapAnalyzer.analyze`.

    Attributes
    ----------
    occupancy : OccupancyMap
        The analysed map.
    labels : (H, W) int32
        0 on free/unknown cells, the obstacle's label on occupied ones.
    obstacles : list of Obstacle
        In scan order; ``obstacles[0]`` is the wall when the map has any occupied cell.
    """

    occupancy: OccupancyMap
    labels: AnyArray
    obstacles: list[Obstacle]

    @property
    def walls(self) -> list[Obstacle]:
        """The outer wall (a list of at most one obstacle)."""
        return [o for o in self.obstacles if o.is_wall]

    @property
    def pillars(self) -> list[Obstacle]:
        """The obstacles that are not the wall."""
        return [o for o in self.obstacles if not o.is_wall]


class MapAnalyzer:
    """Labels the obstacles of an occupancy grid (the report's MapAnalyzer class)."""

    def __init__(self, threshold: int = OCCUPIED_THRESHOLD) -> None:
        self.threshold = threshold

    def analyze(self, occupancy: OccupancyMap) -> MapAnalysis:
        """Label the connected occupied regions of ``occupancy`` in the report's scan order.

        Parameters
        ----------
        occupancy : OccupancyMap
            Grid in world ENU, row 0 = lowest y.

        Returns
        -------
        MapAnalysis
        """
        data = np.asarray(occupancy.data)
        if data.ndim != 2 or data.size == 0:
            raise ValueError(f'occupancy grid must be a non-empty 2D array, got shape {data.shape}')
        occupied_img = data[::-1] > self.threshold  # image order: first row = highest y
        raw, count = ndimage.label(occupied_img, structure=np.ones((3, 3), dtype=bool))
        # First occurrence of each raw label in raster order of the image = the order the report's scan meets it.
        values, first = np.unique(raw.ravel(), return_index=True)
        keep = values > 0
        order = values[keep][np.argsort(first[keep], kind='stable')]
        relabel = np.zeros(count + 1, dtype=np.int32)
        relabel[order] = np.arange(1, len(order) + 1, dtype=np.int32)
        labels = np.ascontiguousarray(relabel[raw][::-1])
        sizes = np.bincount(labels.ravel(), minlength=len(order) + 1)
        boxes = ndimage.find_objects(labels)
        obstacles = [Obstacle(label=k, is_wall=(k == 1), cells=int(sizes[k]), rows=boxes[k - 1][0],
                              cols=boxes[k - 1][1]) for k in range(1, len(order) + 1)]
        return MapAnalysis(occupancy=occupancy, labels=labels, obstacles=obstacles)
