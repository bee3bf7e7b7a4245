"""ORB-SLAM2's feature distribution (level quotas, quadtree, no duplicates across levels); stereo at depth edges."""

import cv2
import numpy as np
import pytest
import reference_distribution  # tests/reference_distribution.py
from scipy.spatial import cKDTree

from ts_drake.scenario import Scenario, load_scenario
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.distribution import distribute, level_quotas, quadtree_select
from ts_drake.slam.frontend import FrontEnd, FrontEndConfig
from ts_drake.slam.frontend_truth import OFF_PX, disparity_errors, distinct_count
from ts_drake.slam.orb import OrbExtractor
from ts_drake.trajectory.desired import make_trajectory


def test_level_quotas_fall_by_the_scale_and_sum_to_the_budget():
    quotas = level_quotas(800, 1.15, 12)
    assert sum(quotas) == 800
    # ORB-SLAM2's first level: N (1 - 1/s) / (1 - 1/s^L).
    assert quotas[0] == round(800 * (1 - 1 / 1.15) / (1 - 1.15**-12))
    ratios = np.array(quotas[1:-1]) / np.array(quotas[:-2])
    assert np.allclose(ratios, 1 / 1.15, atol=0.03)


def test_quadtree_keeps_isolated_points_and_the_strongest_of_a_cluster():
    rng = np.random.default_rng(0)
    cluster = rng.uniform(0, 10, (500, 2))
    isolated = np.array([[600.0, 20.0], [620.0, 460.0], [300.0, 400.0], [50.0, 450.0]])
    uv = np.vstack([cluster, isolated])
    response = rng.uniform(0, 1, len(uv))
    strongest = int(np.argmax(response[:500]))
    kept = quadtree_select(uv, response, 8)
    assert len(kept) == 8
    assert set(range(500, 504)) <= set(kept)  # every isolated point survives the crowd
    assert strongest in kept
    # Strongest-first selection would have kept the cluster alone.
    assert set(np.argsort(-response)[:8]) <= set(range(500))


def test_quadtree_returns_everything_when_under_budget():
    uv = np.array([[1.0, 1.0], [5.0, 5.0]])
    assert list(quadtree_select(uv, np.ones(2), 10)) == [0, 1]


@pytest.mark.parametrize("seed", range(40))
def test_the_compiled_quadtree_keeps_what_the_numpy_one_keeps(seed):
    """Random clouds with clusters, coincident points, equal responses and budgets around their size."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 900))
    uv = rng.uniform(0, [640, 480], (n, 2))
    if seed % 3 == 0:  # clusters and exact duplicates
        uv[: n // 2] = rng.uniform(100, 104, (n // 2, 2))
        uv[: n // 8] = uv[0]
    if seed % 4 == 0:  # integer pixels, as on level 0
        uv = np.round(uv)
    response = rng.integers(0, 5, n).astype(float) if seed % 2 else rng.uniform(0, 1, n)
    for budget in (1, max(1, n // 10), max(1, n // 2), n - 1, n, n + 5):
        budget = max(budget, 1)
        assert np.array_equal(quadtree_select(uv, response, budget),
                              reference_distribution.quadtree_select(uv, response, budget)), (n, budget)


def test_the_compiled_distribution_keeps_what_the_numpy_one_keeps_on_rendered_views(camera_views):
    config = FrontEndConfig()
    extractor = OrbExtractor(config)
    orb = cv2.ORB_create(nfeatures=config.candidates_per_feature * config.n_features, scaleFactor=config.scale_factor,
                         nlevels=config.n_levels, fastThreshold=config.fast_threshold)
    for x in (0.5, 2.0, 3.5):
        camera_views.set_pose([x, 0.0, 0.2 * x])
        for side in ("left", "right"):
            keypoints = orb.detect(cv2.cvtColor(camera_views.color(side), cv2.COLOR_RGB2GRAY), None)
            args = (keypoints, extractor.quotas, config.scale_factor, config.duplicate_px)
            assert np.array_equal(distribute(*args), reference_distribution.distribute(*args))


@pytest.mark.parametrize("size", [(640, 480), (320, 240)])
def test_orb_level_by_level_gives_what_one_orb_call_over_the_pyramid_gave(camera_views, size):
    """The same corners, in the same order, and the same descriptors, on both images of rendered views."""
    config = FrontEndConfig()
    extractor = OrbExtractor(config)
    for x in (0.5, 2.5):
        camera_views.set_pose([x, 0.1 * x, -0.1 * x])
        grays = [cv2.resize(cv2.cvtColor(camera_views.color(side), cv2.COLOR_RGB2GRAY), size) for side in
                 ("left", "right")]
        for got, gray in zip(extractor.extract(*grays), grays):
            expected = reference_distribution.extract_with_one_orb_call(config, gray)
            assert len(got[0]) > 300
            for a, b in zip(got, expected):
                assert a.dtype == b.dtype and np.array_equal(a, b)


def test_features_of_a_rendered_view_are_distinct_and_follow_the_quotas(camera_views):
    config = FrontEndConfig()
    extractor = OrbExtractor(config)
    camera_views.set_pose([1.0, 0.0, 0.3])
    gray = cv2.cvtColor(camera_views.color(), cv2.COLOR_RGB2GRAY)
    ((uv, octave, descriptors),) = extractor.extract(gray)
    assert 0.8 * config.n_features <= len(uv) <= config.n_features
    assert len(descriptors) == len(uv)
    distances, _ = cKDTree(uv).query(uv, k=2)
    assert distances[:, 1].min() > config.duplicate_px
    assert np.all(np.bincount(octave, minlength=config.n_levels) <= extractor.quotas)
    assert np.bincount(octave)[0] == extractor.quotas[0]  # the finest level is full on a textured view


@pytest.fixture(scope="module")
def ss_views(camera_views):
    """Grey stereo pairs and left depth at a pose every 0.5 m along SS (the template with most depth edges)."""
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)
    views = []
    for pose in g.poses_every(0.5):
        camera_views.set_pose(pose)
        gray = [cv2.cvtColor(camera_views.color(side), cv2.COLOR_RGB2GRAY) for side in ("left", "right")]
        views.append((*gray, camera_views.depth()))
    return views


def _stereo_errors(views, config):
    """|disparity error| of every keypoint of the views (NaN: unmatched or no true depth), and near a depth edge."""
    rig = stereo_rig(Scenario().camera)
    front_end = FrontEnd(rig, config)
    errors, near_edge = [], []
    for left, right, depth in views:
        features = front_end.process(left, right)
        e, _, edge = disparity_errors(features, depth, rig.fx_baseline, config)
        matched = np.flatnonzero(np.isfinite(features.u_right))
        errors.append(np.full(len(features), np.nan))
        errors[-1][matched] = e
        near_edge.append(np.zeros(len(features), bool))
        near_edge[-1][matched] = edge
    return np.concatenate(errors), np.concatenate(near_edge)


def test_stereo_matches_next_to_depth_edges_are_good_or_rejected(ss_views):
    errors, near_edge = _stereo_errors(ss_views, FrontEndConfig())
    known = np.isfinite(errors)
    assert np.sum(known & near_edge) > 100 and known.sum() > 1500
    assert np.mean(errors[known] > OFF_PX) <= 0.03
    assert np.mean(errors[known & ~near_edge] > OFF_PX) <= 0.01
    # The small-window check rejects matches (the keypoints are the same without it), and those it
    # rejects are worse than those it keeps: their median disparity error is 3.5 times as large (0.056 against
    # 0.016 px; 2.7 times before the wall textures were turned the right way round). The share off by more
    # than OFF_PX rests on too few matches to test (4 of 90 rejected then, 1 of 94 now).
    unchecked, _ = _stereo_errors(ss_views, FrontEndConfig(refine_check_half_window=0))
    assert np.all(np.isfinite(unchecked[known]))
    rejected = np.isfinite(unchecked) & ~known
    assert rejected.sum() > 50
    assert np.median(unchecked[rejected]) > 2 * np.median(errors[known])


def test_features_along_a_template_have_no_duplicates(ss_views):
    front_end = FrontEnd(stereo_rig(Scenario().camera), FrontEndConfig())
    for left, right, _ in ss_views:
        features = front_end.process(left, right)
        assert distinct_count(features.uv) == len(features)
