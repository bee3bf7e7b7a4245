"""Floor plan of the `corridors` world: a 30 x 30 m building.

    y
    15 +-------------------+-------------------+
       |  NW room          |  NE room          |
       |                   |                   |
     2 +-----   ---------- + ----------   -----+   <- corridor wall, doorways
       |             corridor (4 m)            |
    -2 +-----   ---------- + ----------   -----+
       |  SW room          |  SE room          |
       |                   |                   |
   -15 +-------------------+-------------------+
      -15                  0                  15  x

The plan is data (wall centre lines), shared by the mesh generator and by the
tests that check that every template keeps its distance from the walls.
"""

from dataclasses import dataclass

import numpy as np

WALL_HEIGHT = 2.5
WALL_THICKNESS = 0.2
HALF_SIZE = 15.0  # the building spans [-15, 15] x [-15, 15] m
CORRIDOR_HALF_WIDTH = 2.0
DOORWAYS_X = ((-9.0, -7.0), (7.0, 9.0))  # door gaps in both corridor walls


@dataclass(frozen=True)
class Wall:
    """A straight wall: centre line from (x0, y0) to (x1, y1)."""

    x0: float
    y0: float
    x1: float
    y1: float
    thickness: float = WALL_THICKNESS
    height: float = WALL_HEIGHT


def _corridor_wall(y):
    """A corridor wall at height y, broken by the doorways."""
    edges = [-HALF_SIZE]
    for gap_start, gap_end in DOORWAYS_X:
        edges += [gap_start, gap_end]
    edges.append(HALF_SIZE)
    return [Wall(edges[i], y, edges[i + 1], y) for i in range(0, len(edges), 2)]


def walls():
    """All walls of the building."""
    s, c = HALF_SIZE, CORRIDOR_HALF_WIDTH
    outer = [Wall(-s, -s, s, -s), Wall(s, -s, s, s), Wall(s, s, -s, s), Wall(-s, s, -s, -s)]
    dividers = [Wall(0.0, c, 0.0, s), Wall(0.0, -s, 0.0, -c)]
    return outer + _corridor_wall(c) + _corridor_wall(-c) + dividers


def distance_to_walls(points_xy, wall_list=None):
    """Distance from each point (N x 2) to the nearest wall surface, in metres.

    Negative inside a wall. Walls are treated as 2D rectangles (segments
    thickened by half their thickness); the wall ends are rounded, which is
    conservative by at most half a thickness at a doorway's edge.
    """
    points = np.atleast_2d(np.asarray(points_xy, float))
    best = np.full(len(points), np.inf)
    for w in wall_list or walls():
        a, b = np.array([w.x0, w.y0]), np.array([w.x1, w.y1])
        ab = b - a
        t = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
        d = np.linalg.norm(points - (a + t[:, None] * ab), axis=1) - w.thickness / 2
        best = np.minimum(best, d)
    return best
