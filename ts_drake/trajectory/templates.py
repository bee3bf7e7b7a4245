"""The paper's nine template paths, as waypoints in each template's start frame.

Waypoints are (x m, y m, yaw deg) with x forward and y left of the start pose,
shaped after the paper's Figs. 5 and 9 (docs/method.md); where the
authors' files give waypoints (SS, STS, STT) those are used. Each template has a
default start pose in the `corridors` world (x m, y m, yaw deg) at which the
whole path keeps at least 0.5 m from every wall.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Template:
    suite: str  # "short" or "long"
    waypoints: tuple  # ((x, y, yaw_deg), ...) in the start frame
    start_pose: tuple  # (x, y, yaw_deg) in the world


TEMPLATES = {
    # Short (~4 m): in the 4 m wide corridor, heading +x.
    "SS": Template("short", ((0, 0, 0), (4, 0, 0)), (-12.0, 0.0, 0.0)),
    "SWT": Template("short", ((0, 0, 0), (4, 0.6, 18)), (-6.5, -0.5, 0.0)),
    "SST": Template("short", ((0, 0, 0), (2, 0, 0), (3.8, -0.6, -45)), (-1.0, 0.6, 0.0)),
    "STS": Template("short", ((0, 0, 0), (1.5, 0.25, 20), (4, -1.5, -60)), (4.0, 0.8, 0.0)),
    "STT": Template("short", ((0, 0, 0), (2, 0.5, 8), (4, -0.5, -8), (6, 0, 25)), (-4.0, 0.0, 0.0)),
    # Long (>= 20 m): one per room.
    "LRU": Template("long", ((0, 0, 0), (7.5, 0, 0), (10.3, -2.8, -90), (7.5, -5.6, -180),
                             (2.5, -5.6, -180)), (-13.5, -4.0, 0.0)),
    "LLU": Template("long", ((0, 0, 0), (7.2, -1.2, -5), (11.4, -0.7, 35), (12.9, 1.2, 90),
                             (12.2, 3.0, 140), (9.0, 5.6, 145)), (-14.1, 4.5, 0.0)),
    "LST": Template("long", ((0, 0, 0), (5, 0, 0), (6, -1, -90), (6, -4, -90), (7, -5, 0),
                             (11, -5, 0), (11.9, -5.9, -90), (11, -6.8, -180), (8.5, -6.8, -180)),
                    (1.5, -3.5, 0.0)),
    "LZZ": Template("long", ((0, 0, 0), (9.5, 0, 0), (10.7, -1.2, -90), (9.5, -2.4, -180),
                             (1.5, -2.4, -180), (0.3, -3.6, -90), (1.5, -4.8, 0), (5.5, -4.8, 0)),
                    (2.0, 13.5, 0.0)),
}

SHORT = tuple(name for name, t in TEMPLATES.items() if t.suite == "short")
LONG = tuple(name for name, t in TEMPLATES.items() if t.suite == "long")
