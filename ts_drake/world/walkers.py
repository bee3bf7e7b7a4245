"""People walking across the robot's path: real, textured geometry in the scene, posed kinematically.

Walker i crosses the desired path once, at the point a fraction (i + 1) / (N + 1) along it: it stands
at one side of the corridor, walks across at WALKER_SPEED, perpendicular to the path, and stands at the
other side. It is on the path when the desired pose is LEAD_S short of that point (plus a seeded
jitter), so the robot sees it cross ahead. Nothing collides in this kinematic world.
"""

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ts_drake import MODELS_DIR, noise, se2
from ts_drake.world.build import ObjWriter
from ts_drake.world.textures import poster_wall

WALKER_SIZE = (0.3, 0.5, 1.8)  # depth (along its heading), shoulder width, height [m]
WALKER_SPEED = 1.0  # [m/s]
LEAD_S = 5.0  # a walker crosses the path when the robot is this long short of the crossing [s]
MAX_REACH_M = 2.0  # the farthest a walker goes from the path
WALL_CLEARANCE_M = 0.4  # how near a walker's centre comes to a wall
WALKER_SDF = MODELS_DIR / "walker" / "walker.sdf"
WALKERS = 0x3A1C  # noise stream of the walkers' timing


@dataclass(frozen=True, eq=False)
class WalkerPath:
    """A walker going once from centre - reach * direction to centre + reach * direction at WALKER_SPEED."""

    centre: np.ndarray  # the crossing point on the path (x, y)
    direction: np.ndarray  # unit, across the path
    reach: float  # [m]
    crossing_time: float  # when the walker is at the centre [s]

    def pose(self, t):
        """(x, y, heading) at time t: standing, crossing, then standing again."""
        x, y = self.positions(np.array([t]))[0]
        return np.array([x, y, np.arctan2(self.direction[1], self.direction[0])])

    def positions(self, times):
        """(x, y) at each of `times` (N x 2); the heading is always `direction`."""
        s = np.clip(WALKER_SPEED * (np.asarray(times, float) - self.crossing_time), -self.reach, self.reach)
        return self.centre + s[:, None] * self.direction


def on_walkers(origins, points, times, walkers, margin):
    """Which of the `walkers` each point, seen along the ray from `origins` to `points` (N x 3, world) at
    `times`, is on (its index; -1: none): the ray meets the walker's box as it stood then, and the point
    lies where the ray is inside the box, give or take `margin` (N,) [m] along the ray."""
    origins, points = np.asarray(origins, float), np.asarray(points, float)
    ray = points - origins
    reach = np.linalg.norm(ray, axis=1)
    ray = ray / np.maximum(reach, 1e-12)[:, None]
    half = np.array([WALKER_SIZE[0] / 2, WALKER_SIZE[1] / 2, WALKER_SIZE[2] / 2])
    hit = np.full(len(points), -1)
    for i, walker in enumerate(walkers):
        forward = walker.direction
        left = np.array([-forward[1], forward[0]])
        offset = origins[:, :2] - walker.positions(times)
        # The ray in the walker's box frame (centred, x along its heading), then the slab test.
        o = np.column_stack([offset @ forward, offset @ left, origins[:, 2] - half[2]])
        d = np.column_stack([ray[:, :2] @ forward, ray[:, :2] @ left, ray[:, 2]])
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-half - o) / d, (half - o) / d
        # A ray parallel to a slab is inside it all along, or never.
        inside = np.abs(o) <= half
        lo = np.where(d == 0, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
        hi = np.where(d == 0, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
        enter, leave = lo.max(axis=1), hi.min(axis=1)
        on = (enter <= leave) & (leave > 0) & (reach >= enter - margin) & (reach <= leave + margin)
        hit[on & (hit < 0)] = i
    return hit


def walker_paths(trajectory, plan, count, seed):
    """The paths of `count` walkers along the desired `trajectory` in a world of floor plan `plan`."""
    rng = noise.generator(seed, WALKERS)
    arc = se2.travelled(trajectory.poses)
    paths = []
    for i in range(count):
        k = int(np.searchsorted(arc, arc[-1] * (i + 1) / (count + 1)))
        x, y, heading = trajectory.poses[k]
        direction = np.array([-np.sin(heading), np.cos(heading)])
        reach = min(_free_reach(plan, (x, y), direction), _free_reach(plan, (x, y), -direction))
        paths.append(WalkerPath(np.array([x, y]), direction, max(reach, 0.3),
                                float(trajectory.times[k]) - LEAD_S + float(rng.uniform(-0.5, 0.5))))
    return paths


def _free_reach(plan, start, direction, step=0.05):
    """How far from `start` along `direction` a walker's centre stays WALL_CLEARANCE_M from walls, up to
    MAX_REACH_M."""
    s = np.arange(0.0, MAX_REACH_M + 1e-9, step)
    clear = plan.distance(np.asarray(start) + s[:, None] * direction) > WALL_CLEARANCE_M
    blocked = np.flatnonzero(~clear)
    return float(s[blocked[0] - 1]) if len(blocked) and blocked[0] > 0 else (0.0 if len(blocked) else MAX_REACH_M)


def write_walker(folder: Path, seed=0):
    """The walker model: a textured box (OBJ + MTL + PNG) standing on its footprint, and its SDF."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    image = poster_wall(noise.generator(seed, WALKERS, 1), 256)  # clothes: colours, shapes and print
    cv2.imwrite(str(folder / "walker.png"), image[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 9])
    (folder / "walker.mtl").write_text("newmtl walker\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd walker.png\n")
    d, w, h = WALKER_SIZE[0] / 2, WALKER_SIZE[1] / 2, WALKER_SIZE[2]
    obj = ObjWriter()
    x0, x1, y0, y1 = -d, d, -w, w
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for corners in ([(x1, y0, 0), (x1, y1, 0), (x1, y1, h), (x1, y0, h)],  # front (+x), then round
                    [(x1, y1, 0), (x0, y1, 0), (x0, y1, h), (x1, y1, h)],
                    [(x0, y1, 0), (x0, y0, 0), (x0, y0, h), (x0, y1, h)],
                    [(x0, y0, 0), (x1, y0, 0), (x1, y0, h), (x0, y0, h)],
                    [(x0, y0, h), (x1, y0, h), (x1, y1, h), (x0, y1, h)]):  # top
        obj.quad("walker", corners, uv)
    (folder / "walker.obj").write_text("\n".join(["mtllib walker.mtl", *obj.lines]) + "\n")
    sdf = folder / "walker.sdf"
    sdf.write_text(_SDF)
    return sdf


_SDF = """<?xml version="1.0"?>
<!-- Generated by ts_drake.world.walkers.write_walker: a person as a textured box, 0.3 x 0.5 x 1.8 m. -->
<sdf version="1.9">
  <model name="walker">
    <link name="body">
      <visual name="body">
        <geometry>
          <mesh><uri>walker.obj</uri></mesh>
        </geometry>
      </visual>
    </link>
  </model>
</sdf>
"""
