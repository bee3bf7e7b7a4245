"""The replenishment outer loop: when it fires, what the new segment starts from, horizons, TS+PO on LRU."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from ts_drake.diagram import build_loop
from ts_drake.scenario import load_scenario
from ts_drake.simulation import run

EXACT = "servo: {features: ground_truth}, outputs: {replay: false, plots: false}"


def _simulate(text):
    scenario = load_scenario(None, "{" + text + "}")
    loop = build_loop(scenario)
    simulator = Simulator(loop.diagram)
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


def test_ts_po_with_exact_features_tracks_lru_within_twice_po():
    ts_po = run(load_scenario(None, "{method: ts_po, trajectory: {name: LRU}, " + EXACT + "}"), progress=False)
    po = run(load_scenario(None, "{method: po, trajectory: {name: LRU}, outputs: {replay: false, plots: false}}"),
             progress=False)
    assert not ts_po.metrics["failed"] and ts_po.metrics["replenishments"] >= 2
    assert ts_po.metrics["ale_cm"] < 2.0 * po.metrics["ale_cm"]
    assert ts_po.metrics["pose_queries_per_m"] < 1.0 < po.metrics["pose_queries_per_m"]
