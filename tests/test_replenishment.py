"""The replenishment outer loop: its rule alone, when it fires, what the new segment starts from, horizons,
TS+PO on LRU."""

import numpy as np
import pytest

from ts_drake.diagram import build_loop
from ts_drake.feature_set import FeatureSet
from ts_drake.scenario import load_scenario
from ts_drake.servo.generator import NO_POOL, DesiredFeatures, FeaturePool
from ts_drake.servo.supervisor import ReplenishmentConfig, decide
from ts_drake.simulation import run, simulator_for

EXACT = "servo: {features: ground_truth}, outputs: {replay: false, plots: false, mcap: false}"


def _features(ids, time=5.0, tracking=True):
    n = len(ids)
    return FeatureSet(int(time * 30), time, tracking, np.asarray(ids), np.zeros((n, 2)), np.ones(n), np.ones((n, 3)),
                      np.ones((n, 3)))


def _pool(ids, time=0.0):
    return FeaturePool(0, time, np.zeros(3), np.asarray(ids), np.ones((len(ids), 3)))


def _desired(ids):
    n = len(ids)
    return DesiredFeatures(5.0, 0, np.asarray(ids), np.zeros((n, 2)), np.ones(n))


TAU = ReplenishmentConfig().threshold  # 10


def test_rule_waits_for_a_tracked_feature_set_then_takes_the_first_pool():
    config = ReplenishmentConfig()
    assert decide(_features([1, 2, 3], tracking=False), NO_POOL, _desired([]), config).action == "wait"
    assert decide(_features([]), NO_POOL, _desired([]), config).action == "wait"
    never = FeatureSet(-1, -np.inf, True, np.arange(3), np.zeros((3, 2)), np.ones(3), np.ones((3, 3)), np.ones((3, 3)))
    assert decide(never, NO_POOL, _desired([]), config).action == "wait"
    first = decide(_features([1, 2, 3]), NO_POOL, _desired([]), config)
    assert first.action == "first" and first.matched is None


def test_rule_replenishes_at_tau_shared_ids_and_not_above():
    config = ReplenishmentConfig()
    seen = np.arange(100, 140)  # 40 features in S, of which the pool predicts k
    for k, action in ((TAU + 1, "keep"), (TAU, "replenish"), (0, "replenish")):
        decision = decide(_features(seen), _pool(seen), _desired(np.r_[seen[:k], np.arange(500, 520)]), config)
        assert (decision.action, decision.matched) == (action, k)
        assert decision.reason == ("threshold" if action == "replenish" else "")


def test_rule_needs_more_than_tau_features_to_replenish_from():
    seen = np.arange(TAU)  # only tau features seen, none predicted
    decision = decide(_features(seen), _pool([99]), _desired([99]), ReplenishmentConfig())
    assert decision.action == "keep" and decision.matched == 0
    assert decide(_features(np.arange(TAU + 1)), _pool([99]), _desired([99]), ReplenishmentConfig()).action == \
        "replenish"


def test_rule_ends_a_segment_at_its_horizon():
    seen = np.arange(50)
    config = ReplenishmentConfig(horizon_s=2.0)
    for t, action in ((1.99, "keep"), (2.0, "replenish"), (3.5, "replenish")):
        decision = decide(_features(seen, time=t), _pool(seen, time=0.0), _desired(seen), config)
        assert decision.action == action and decision.matched == 50
        assert decision.reason == ("horizon" if action == "replenish" else "")
    # Both due: the threshold is the reason given.
    short = decide(_features(seen, time=3.0), _pool(seen), _desired(seen[:TAU]), config)
    assert (short.action, short.reason) == ("replenish", "threshold")
    # No horizon: a pool serves as long as it predicts more than tau features.
    assert decide(_features(seen, time=1e3), _pool(seen), _desired(seen), ReplenishmentConfig()).action == "keep"


def test_rule_disabled_keeps_the_pool_without_checking():
    seen = np.arange(50)
    decision = decide(_features(seen), _pool(seen), _desired([]), ReplenishmentConfig(enabled=False))
    assert decision.action == "keep" and decision.matched is None


def _simulate(text):
    scenario = load_scenario(None, "{" + text + "}")
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.AdvanceTo(loop.trajectory.duration)
    return scenario, loop


@pytest.fixture(scope="module")
def lru_exact():
    # Exact features and a noise-free plant with a fast wheel response (the default 0.1 s lags the
    # heading by a few tenths of a degree in turns): the robot stays on g*(t), so a new
    # segment's S* must start where the features are seen.
    return _simulate("method: ts, trajectory: {name: LRU}, plant: {slip_std: 0.0, velocity_time_constant: 0.01}, "
                     + EXACT)


def test_trigger_fires_when_the_pool_falls_to_tau_and_not_before(lru_exact):
    scenario, loop = lru_exact
    tau = scenario.replenishment.threshold
    supervisor = loop.supervisor
    assert len(supervisor.replenishments) >= 2
    times = [r.time for r in supervisor.replenishments]
    checks = np.array(supervisor.checks)
    for k, r in enumerate(supervisor.replenishments):
        assert r.reason == "threshold" and r.matched <= tau
        # Every check of the segment it ends, before it, still had more than tau features.
        start = times[k - 1] if k else -np.inf
        before = checks[(checks[:, 0] > start + 1e-9) & (checks[:, 0] < r.time - 1e-9)]
        assert len(before) > 0 and np.all(before[:, 1] > tau)
    assert [p.index for p in supervisor.pools] == list(range(len(times) + 1))


def test_a_new_segment_starts_from_what_the_camera_sees(lru_exact):
    _, loop = lru_exact
    steps = loop.controller.steps
    for k, r in enumerate(loop.supervisor.replenishments):
        # The control step of the replenishment instant already servos on the new pool, and S* of
        # the re-used ids is where they are tracked.
        step = next(s for s in steps if s.time > r.time - 1e-9)
        assert step.time == pytest.approx(r.time) and step.pool == k + 1
        assert step.matched > 20
        error = np.linalg.norm(step.uv - step.uv_desired, axis=1)
        assert np.median(error) < 1.0


def test_the_horizon_sets_the_segment_length():
    _, whole = _simulate("method: ts, trajectory: {name: SS}, " + EXACT)
    _, two_s = _simulate("method: ts, trajectory: {name: SS}, replenishment: {horizon_s: 2.0}, " + EXACT)
    duration = two_s.trajectory.duration
    assert len(whole.supervisor.replenishments) == 0  # 4 m of corridor: the first pool lasts
    count = len(two_s.supervisor.replenishments)
    assert int(duration / 2.0) - 1 <= count <= int(duration / 2.0)
    assert all(r.reason == "horizon" for r in two_s.supervisor.replenishments)
    gaps = np.diff([0.0] + [r.time for r in two_s.supervisor.replenishments])
    np.testing.assert_allclose(gaps, 2.0, atol=1.5 / 30)


@pytest.mark.slow
def test_ts_po_with_exact_features_tracks_lru_within_twice_po():
    ts_po = run(load_scenario(None, "{method: ts_po, trajectory: {name: LRU}, " + EXACT + "}"), progress=False)
    po = run(load_scenario(None, "{method: po, trajectory: {name: LRU}, "
                                 "outputs: {replay: false, plots: false, mcap: false}}"), progress=False)
    assert not ts_po.metrics["failed"] and ts_po.metrics["replenishments"] >= 2
    assert ts_po.metrics["ale_cm"] < 2.0 * po.metrics["ale_cm"]
    assert ts_po.metrics["pose_queries_per_m"] < 1.0 < po.metrics["pose_queries_per_m"]
