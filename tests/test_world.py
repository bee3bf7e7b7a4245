"""The rendered world: every view along every template is lit and rich in ORB features."""

import cv2
import numpy as np
import pytest

from ts_drake.scenario import load_scenario
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.world import layout

# The paper's SLAM front end: ORB, 800 features, scale 1.15, 12 levels.
ORB = cv2.ORB_create(nfeatures=800, scaleFactor=1.15, nlevels=12)


def test_floor_plan():
    walls = layout.walls()
    xs = [c for w in walls for c in (w.x0, w.x1)]
    assert max(xs) - min(xs) == pytest.approx(30.0)
    assert all(w.height == 2.5 for w in walls)
    # Inside a room, in the corridor, and inside a wall.
    d = layout.distance_to_walls([[-7.5, 8.0], [5.0, 0.0], [0.0, 8.0]])
    assert d[0] > 5 and d[1] == pytest.approx(1.9) and d[2] < 0


def grey_views(views, name, spacing):
    """(pose, grey left image) every `spacing` m along the template `name`."""
    g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {name}}}}}").trajectory)
    for pose in g.poses_every(spacing):
        views.set_pose(pose)
        yield pose, cv2.cvtColor(views.color(), cv2.COLOR_RGB2GRAY)


def assert_lit_with_orb_features(views, name):
    counts = []
    for pose, grey in grey_views(views, name, 0.5):
        counts.append(len(ORB.detect(grey)))
        assert 60 < grey.mean() < 190, f"view at {pose} is too dark or too bright"
        assert (grey < 8).mean() < 0.05 and (grey > 247).mean() < 0.05, f"view at {pose} is clipped"
    assert min(counts) >= 300, f"{name}: fewest ORB keypoints {min(counts)} (median {np.median(counts)})"


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_every_view_is_lit_and_has_orb_features(camera_views, name):
    assert_lit_with_orb_features(camera_views, name)
