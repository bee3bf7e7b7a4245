"""TS+'s options of the servo law, each against a closed form or a simulation of exact features."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from ts_drake.se2 import integrate_unicycle
from ts_drake.sensors.camera import (
    CameraConfig,
    intrinsic_matrix,
    left_camera_pose,
    project_points,
    robot_pose_transform,
)
from ts_drake.servo.feature_trajectory import desired_depth_sensitivity, desired_features
from ts_drake.servo.jacobian import feature_columns
from ts_drake.servo.law import ServoLaw, trajectory_servoing_law
from ts_drake.servo.weights import depth_row_weights, depth_sigma

CONFIG = CameraConfig()
K = intrinsic_matrix(CONFIG)
X_RC = left_camera_pose(CONFIG)
rng = np.random.default_rng(5)
POINTS_W = np.column_stack([rng.uniform(2, 9, 80), rng.uniform(-3, 3, 80), rng.uniform(0.0, 2.5, 80)])
IDS = np.arange(80)
LAW = ServoLaw.for_camera(CONFIG, 3.0)


def S(ids, uv, depth, **extra):
    return SimpleNamespace(ids=ids, uv=uv, depth=depth, **extra)


def features(pose):
    u, v, z = project_points(CONFIG, robot_pose_transform(pose) @ X_RC, POINTS_W)
    return np.column_stack([u, v]), z


def _servo_straight(law, start, seconds=0.6, dt=0.002):
    """Desired: along x at 0.3 m/s from the origin; the robot starts at `start`. Returns times and poses."""
    pose, poses = np.asarray(start, float), []
    for k in range(int(seconds / dt)):
        desired = np.array([0.3 * k * dt, 0.0, 0.0])
        uv, z = features(pose)
        uv_d, z_d = features(desired)
        c = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (0.3, 0.0), law)
        poses.append(pose - desired)
        pose = integrate_unicycle(pose, c.v, c.w, dt)
    return np.arange(len(poses)) * dt, np.array(poses)


def test_linear_velocity_removes_an_along_track_offset_at_about_the_gain():
    t, offsets = _servo_straight(replace(LAW, linear_velocity=True), (-0.05, 0.0, 0.0))
    along = -offsets[:, 0]
    rate = -np.polyfit(t[10:], np.log(along[10:]), 1)[0]
    assert rate == pytest.approx(LAW.gain, rel=0.2)
    assert np.abs(offsets[:, 1]).max() < 1e-3  # and it does not steer off the line for it
    # The paper's law holds v = v*: the same offset stays.
    _, held = _servo_straight(LAW, (-0.05, 0.0, 0.0))
    assert -held[-1, 0] == pytest.approx(0.05, abs=1e-6)


def test_a_regulated_v_stays_within_its_bounds():
    uv, z = features(np.zeros(3))
    law = replace(LAW, linear_velocity=True, max_linear_velocity=0.5)
    far_behind = trajectory_servoing_law(S(IDS, uv, z), S(IDS, *features((1.0, 0.0, 0.0))), (0.3, 0.0), law)
    ahead = trajectory_servoing_law(S(IDS, uv, z), S(IDS, *features((-1.0, 0.0, 0.0))), (0.3, 0.0), law)
    assert far_behind.v == 0.5 and ahead.v == 0.0


@pytest.mark.parametrize("weighting", ["huber", "tukey"])
def test_robust_weights_reject_gross_outliers(weighting):
    # A heading error of 0.03 rad, and 8 of the 80 features mismatched by 40 px the same way (a
    # walker's points, say).
    uv, z = features((0.0, 0.0, 0.03))
    uv_d, z_d = features(np.zeros(3))
    bad = rng.choice(80, 8, replace=False)
    corrupted = uv.copy()
    corrupted[bad, 0] += 40.0
    clean = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (0.3, 0.0), LAW)
    plain = trajectory_servoing_law(S(IDS, corrupted, z), S(IDS, uv_d, z_d), (0.3, 0.0), LAW)
    robust = trajectory_servoing_law(S(IDS, corrupted, z), S(IDS, uv_d, z_d), (0.3, 0.0),
                                     replace(LAW, weighting=weighting))
    assert abs(plain.w - clean.w) > 0.2 * abs(clean.w)  # the outliers matter to least squares
    assert robust.w == pytest.approx(clean.w, rel=0.05)
    assert robust.downweighted == 8 if weighting == "tukey" else robust.downweighted >= 8
    # Without outliers nothing is refused.
    assert trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (0.3, 0.0),
                                   replace(LAW, weighting=weighting)).downweighted == 0


def test_the_depth_sensitivity_is_the_derivative_and_its_spread_the_monte_carlo_one():
    pool_pose, desired_pose = np.zeros(3), np.array([0.6, 0.15, 0.2])
    X_WC = robot_pose_transform(pool_pose) @ X_RC
    p_C = X_WC.inverse().multiply(POINTS_W.T).T
    p_C = p_C[p_C[:, 2] > 0.5]
    sensitivity = desired_depth_sensitivity(p_C, pool_pose, desired_pose, X_RC, CONFIG)
    ray = p_C / p_C[:, 2:3]
    step = 1e-4
    u0, v0, _, _ = desired_features(p_C - step * ray, pool_pose, desired_pose, X_RC, CONFIG)
    u1, v1, _, _ = desired_features(p_C + step * ray, pool_pose, desired_pose, X_RC, CONFIG)
    np.testing.assert_allclose(sensitivity, np.column_stack([u1 - u0, v1 - v0]) / (2 * step), rtol=1e-5, atol=1e-6)
    # Stereo depth noise of the pool's points spreads S* by |ds*/dZ| sigma_Z (to first order).
    sigma_Z = depth_sigma(p_C[:, 2], K[0, 0], CONFIG.baseline, 0.15)
    samples = []
    for _ in range(2000):
        noisy = p_C + (rng.normal(size=len(p_C)) * sigma_Z)[:, None] * ray
        u, v, _, _ = desired_features(noisy, pool_pose, desired_pose, X_RC, CONFIG)
        samples.append(np.column_stack([u, v]))
    spread = np.std(samples, axis=0)
    predicted = np.abs(sensitivity) * sigma_Z[:, None]
    moving = predicted > 0.05
    np.testing.assert_allclose(spread[moving], predicted[moving], rtol=0.15)


def test_depth_weights_trust_near_points_more():
    pool_pose, desired_pose = np.zeros(3), np.array([0.5, 0.0, 0.1])
    X_WC = robot_pose_transform(pool_pose) @ X_RC
    p_C = X_WC.inverse().multiply(POINTS_W.T).T
    u, v, z, visible = desired_features(p_C, pool_pose, desired_pose, X_RC, CONFIG)
    p_C, z = p_C[visible], z[visible]
    desired = S(IDS[visible], np.column_stack([u[visible], v[visible]]), z, pool_depth=p_C[:, 2],
                depth_sensitivity=desired_depth_sensitivity(p_C, pool_pose, desired_pose, X_RC, CONFIG))
    weights = depth_row_weights(desired.depth_sensitivity, desired.pool_depth, K[0, 0], CONFIG.baseline, 0.15, 1.0)
    variance = 1.0 + np.square(desired.depth_sensitivity * depth_sigma(desired.pool_depth, K[0, 0], CONFIG.baseline,
                                                                       0.15)[:, None])
    np.testing.assert_allclose(weights, 1.0 / variance.reshape(-1))
    # To first order |ds*/dZ| sigma_Z = t_perp sigma_d / B does not depend on the depth: the
    # spread grows with the camera's translation since the pool, across each point's ray.
    farther = np.array([1.5, 0.0, 0.1])
    sens_far = desired_depth_sensitivity(p_C, pool_pose, farther, X_RC, CONFIG)
    weights_far = depth_row_weights(sens_far, desired.pool_depth, K[0, 0], CONFIG.baseline, 0.15, 1.0)
    assert np.median(weights_far) < np.median(weights) < 1.0
    # The law runs with them, and on the trajectory still returns the feedforward.
    at = S(desired.ids, desired.uv, desired.depth)
    command = trajectory_servoing_law(at, desired, (0.3, 0.1), replace(LAW, weighting="depth"))
    assert command.w == pytest.approx(0.1, abs=1e-9)



def test_depth_weights_give_w_the_least_variance_the_propagated_noise_allows():
    # Without the feedforward, w is linear in S*: dw/ds*_i = lambda W_i L2_i / sum(W L2^2). With S*'s rows
    # noisy by their propagated stds sigma_i, var(w) = sum((dw/ds*_i sigma_i)^2), and the least possible
    # (Gauss-Markov: W_i = 1 / sigma_i^2) is lambda^2 / sum(L2_i^2 / sigma_i^2).
    pool_pose, desired_pose = np.zeros(3), np.array([1.2, 0.3, 0.25])
    p_C = (robot_pose_transform(pool_pose) @ X_RC).inverse().multiply(POINTS_W.T).T
    u, v, z, visible = desired_features(p_C, pool_pose, desired_pose, X_RC, CONFIG)
    p_C, uv_d, z = p_C[visible], np.column_stack([u[visible], v[visible]]), z[visible]
    sensitivity = desired_depth_sensitivity(p_C, pool_pose, desired_pose, X_RC, CONFIG)
    desired = S(IDS[visible], uv_d, z, pool_depth=p_C[:, 2], depth_sensitivity=sensitivity)
    sigma = np.sqrt(1.0 + np.square(sensitivity * depth_sigma(p_C[:, 2], K[0, 0], CONFIG.baseline,
                                                              0.15)[:, None])).reshape(-1)
    assert sigma.max() > 3 * sigma.min()  # the spread differs enough between rows to matter
    tracked = S(desired.ids, uv_d + 2.0, z)
    L2 = feature_columns(uv_d[:, 0] + 2.0, uv_d[:, 1] + 2.0, z, K, LAW.twist_map)[1]

    def gradient(weighting):
        law = replace(LAW, feedforward=False, weighting=weighting)
        w0 = trajectory_servoing_law(tracked, desired, (0.3, 0.1), law).w
        out = np.empty(2 * len(z))
        for i in range(len(out)):
            moved = uv_d.copy().reshape(-1)
            moved[i] += 1.0
            shifted = S(desired.ids, moved.reshape(-1, 2), z, pool_depth=p_C[:, 2], depth_sensitivity=sensitivity)
            out[i] = trajectory_servoing_law(tracked, shifted, (0.3, 0.1), law).w - w0
        return out

    weighted, plain = gradient("depth"), gradient("none")
    np.testing.assert_allclose(weighted / L2 * sigma**2, np.median(weighted / L2 * sigma**2), rtol=1e-6)
    least = LAW.gain**2 / np.sum(np.square(L2 / sigma))
    assert np.sum(np.square(weighted * sigma)) == pytest.approx(least, rel=1e-6)
    assert np.sum(np.square(plain * sigma)) > 1.2 * least

@pytest.mark.parametrize("weighting", ["none", "depth"])
def test_the_options_solve_their_least_squares(weighting):
    # The law solves from weighted sums of per-row products; here the same problems by np.linalg.lstsq:
    # (v, w) jointly, then w for the bounded v with the smoothing penalty mu (w - w_prev)^2.
    uv, z = features((0.02, 0.01, 0.03))
    desired = S(IDS, *features(np.zeros(3)), depth_sensitivity=rng.normal(0, 30, (80, 2)),
                pool_depth=rng.uniform(1, 8, 80))
    law = replace(LAW, linear_velocity=True, weighting=weighting, smoothing_s=0.1, period_s=1 / 30)
    L1, L2 = feature_columns(uv[:, 0], uv[:, 1], z, K, LAW.twist_map)
    L1_d, L2_d = feature_columns(desired.uv[:, 0], desired.uv[:, 1], desired.depth, K, LAW.twist_map)
    target = 0.3 * L1_d + 0.1 * L2_d - LAW.gain * (uv - desired.uv).reshape(-1)
    root_w = np.ones_like(target)
    if weighting == "depth":  # each row whitened by its std
        spread = desired.depth_sensitivity * depth_sigma(desired.pool_depth, K[0, 0], law.baseline,
                                                         law.disparity_sigma)[:, None]
        root_w = 1.0 / np.sqrt(law.pixel_sigma**2 + np.square(spread)).reshape(-1)
    v, w = np.linalg.lstsq(np.column_stack([L1, L2]) * root_w[:, None], target * root_w)[0]
    unpenalised = trajectory_servoing_law(S(IDS, uv, z), desired, (0.3, 0.1), replace(law, smoothing_s=0.0))
    assert (unpenalised.v, unpenalised.w) == pytest.approx((v, w), rel=1e-9)
    mu = law.smoothing_s / law.period_s * np.sum(np.square(L2 * root_w))
    a = np.append(L2 * root_w, np.sqrt(mu))
    b = np.append((target - L1 * v) * root_w, np.sqrt(mu) * -0.2)
    smoothed = trajectory_servoing_law(S(IDS, uv, z), desired, (0.3, 0.1), law, previous_w=-0.2)
    assert (smoothed.v, smoothed.w) == pytest.approx((v, np.linalg.lstsq(a[:, None], b)[0][0]), rel=1e-9)
    # Bounded: the same w least squares at v = the bound.
    bounded = trajectory_servoing_law(S(IDS, uv, z), desired, (0.3, 0.1), replace(law, max_linear_velocity=0.9 * v),
                                      previous_w=-0.2)
    b = np.append((target - L1 * 0.9 * v) * root_w, np.sqrt(mu) * -0.2)
    assert (bounded.v, bounded.w) == pytest.approx((0.9 * v, np.linalg.lstsq(a[:, None], b)[0][0]), rel=1e-9)


def test_smoothing_is_a_first_order_low_pass_and_lowers_the_total_variation():
    uv_d, z_d = features(np.zeros(3))
    law = replace(LAW, smoothing_s=0.1, period_s=1 / 30)
    noise = np.random.default_rng(9)
    plain, smooth, previous = [], [], 0.0
    for _ in range(200):
        uv = uv_d + noise.normal(0.0, 1.0, uv_d.shape)
        raw = trajectory_servoing_law(S(IDS, uv, z_d), S(IDS, uv_d, z_d), (0.3, 0.0), LAW).w
        filtered = trajectory_servoing_law(S(IDS, uv, z_d), S(IDS, uv_d, z_d), (0.3, 0.0), law, previous_w=previous).w
        # Exactly w = (w_ls + k w_prev) / (1 + k), k = tau / dt.
        k = 0.1 * 30
        assert filtered == pytest.approx((raw + k * previous) / (1 + k), rel=1e-9, abs=1e-12)
        plain.append(raw)
        smooth.append(filtered)
        previous = filtered
    assert np.abs(np.diff(smooth)).sum() < 0.3 * np.abs(np.diff(plain)).sum()
    # A step with too few features (a dropped frame) low-passes the feedforward w* alike: no jump to w*.
    none = S(IDS[:0], uv_d[:0], z_d[:0])
    fallback = trajectory_servoing_law(none, S(IDS, uv_d, z_d), (0.3, 0.2), law, previous_w=previous)
    assert fallback.fallback and fallback.v == 0.3
    assert fallback.w == pytest.approx((0.2 + k * previous) / (1 + k), rel=1e-12)
    assert trajectory_servoing_law(none, S(IDS, uv_d, z_d), (0.3, 0.2), LAW, previous_w=previous).w == 0.2


def test_latency_compensation_removes_the_lag_on_a_constant_twist():
    # The robot follows the desired arc exactly at (v, w) = (0.3, 0.4); S comes from an image 28 ms old.
    v, w, latency = 0.3, 0.4, 0.028
    now = np.array([0.2, 0.05, 0.3])
    then = integrate_unicycle(now, v, w, -latency)
    uv, z = features(then)
    uv_d, z_d = features(now)
    lagged = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (v, w), LAW)
    compensated = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (v, w), LAW,
                                          applied_motion=integrate_unicycle(np.zeros(3), v, w, latency))
    assert abs(lagged.w - w) > 0.5 * LAW.gain * w * latency  # the stale image reads as a heading error
    assert compensated.w == pytest.approx(w, abs=1e-9)


def test_the_motion_under_commands_integrates_the_held_commands():
    from ts_drake.se2 import motion_under_commands

    history = np.array([[np.nan, np.nan, np.nan], [0.0, 0.3, 0.0], [0.1, 0.3, 0.5], [0.2, 0.0, 0.0]])
    expected = integrate_unicycle(integrate_unicycle(np.zeros(3), 0.3, 0.0, 0.05), 0.3, 0.5, 0.05)
    np.testing.assert_allclose(motion_under_commands(history, 0.05, 0.15), expected, atol=1e-15)
    np.testing.assert_allclose(motion_under_commands(history, 0.25, 0.3), np.zeros(3))


def test_ts_with_every_option_on_exact_features_and_slip():
    # STT with the calibrated slip and exact features: each option runs in the loop; regulating v
    # corrects the along-track error the slip builds up, which the paper's law cannot (TE).
    from ts_drake.scenario import load_scenario
    from ts_drake.simulation import run

    text = ("{method: ts, trajectory: {name: STT}, servo: {features: ground_truth%s}, "
            "outputs: {replay: false, plots: false, mcap: false}}")
    paper = run(load_scenario(None, text % ""), progress=False).metrics
    every = run(load_scenario(None, text % ", linear_velocity: true, weighting: huber, smoothing_s: 0.05, "
                              "latency_compensation: true"), progress=False).metrics
    print({k: (round(paper[k], 3), round(every[k], 3)) for k in ("ale_cm", "te_cm", "acs")})
    assert not every["failed"] and every["ale_cm"] < 1.5 * paper["ale_cm"]
    assert every["te_cm"] < 0.6 * paper["te_cm"]
    assert "features_downweighted" in every and "features_downweighted" not in paper


def test_the_commanded_motion_prior_predicts_a_known_arc_exactly():
    from ts_drake.slam.system import SlamEstimatorSystem, SlamSystemConfig

    system = SlamEstimatorSystem(CONFIG, SlamSystemConfig(motion_prior="commanded"), start_pose=np.zeros(3), seed=0)
    context = system.CreateDefaultContext()
    # The plant's period is 5 ms: straight at 0.3 m/s, then from 10 ms an arc at 0.4 rad/s.
    for k in range(8):
        context.SetTime(0.005 * k)
        system.command_input.FixValue(context, [0.3, 0.0 if k < 2 else 0.4])
        system._record_command(context)
    model = system.estimator.motion_model
    assert [c[0] for c in model.commands.rows] == [0.0, 0.01]  # changes only
    predicted = model.commanded_motion(0.0, 1 / 30)
    poses = [np.zeros(3), integrate_unicycle(integrate_unicycle(np.zeros(3), 0.3, 0.0, 0.01), 0.3, 0.4, 1 / 30 - 0.01)]
    X_WC = [(robot_pose_transform(p) @ X_RC).GetAsMatrix4() for p in poses]
    np.testing.assert_allclose(predicted, np.linalg.inv(X_WC[0]) @ X_WC[1], atol=1e-12)
    # The estimator's guess is the last pose moved by it.
    np.testing.assert_allclose(model.predict(X_WC[0], 0.0, 1 / 30, False, 0.0), X_WC[1], atol=1e-12)


@pytest.mark.slow
def test_the_slam_in_the_loop_predicts_from_the_commands():
    from ts_drake.diagram import build_loop
    from ts_drake.scenario import load_scenario
    from ts_drake.simulation import simulator_for

    scenario = load_scenario(None, "{method: ts, trajectory: {name: SS}, slam: {motion_prior: commanded}, "
                                   "outputs: {replay: false}}")
    loop = build_loop(scenario)
    simulator_for(loop, scenario).AdvanceTo(1.0)
    errors = loop.slam.estimator.prediction_errors
    assert len(errors) >= 25 and len(loop.slam.estimator.motion_model.commands) > 1
    assert np.median(errors) < 0.005  # the commands' motion, 1 cm per frame, is predicted to a few mm
