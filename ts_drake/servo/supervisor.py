"""ReplenishmentSupervisor: the outer loop that keeps trajectory servoing supplied with features (eq. 16).

On each published feature set (the rule is the plain function `decide`) it counts nF = |ids(S) ∩ ids(S*)|, the tracked
features that the current pool still predicts. The first published set becomes
the first pool. When nF <= tau, or when the segment has lasted its horizon, the
segment ends: the supervisor queries the pose believed at the current image
(SLAM for `ts`, ground truth for `ts_po`; the only pose queries TS makes) and
the features observed now become the next pool, from which the generator
synthesises the next segment of S*(t) for the future desired poses.

Regeneration takes no simulated time, and the command never sees a stale
segment: at each instant Drake applies the unrestricted updates (this
supervisor's) before it computes the discrete ones (the controller's), so the
control step at the replenishment instant already servos on the new pool. A
replenishment is skipped, and tried again on the next image, while the source
is lost or sees no more than tau features.
"""

import typing
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ts_drake.checks import positive, require
from ts_drake.feature_set import empty_features
from ts_drake.ranges import closed
from ts_drake.servo.generator import NO_DESIRED_FEATURES, NO_POOL, pool_from
from ts_drake.servo.matching import match
from ts_drake.yaml_schema import show


@dataclass
class ReplenishmentConfig:
    # Replenish at all; false: the first pool serves the whole run (as for VS+, which has no pose
    # to replenish with).
    enabled: bool = True
    # tau: a segment ends when the tracked features its pool predicts fall to this count (paper: 10).
    threshold: int = 10
    # Longest segment [s]; null: a pool serves until it runs out (the authors' code: 2 s).
    horizon_s: typing.Optional[float] = None
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"threshold": closed(0, 20000), "horizon_s": closed(0.1, 3600, " s")}


def check_replenishment(r: ReplenishmentConfig):
    """ConfigError naming the field (`replenishment.`) for a bad value."""
    require(isinstance(r.threshold, int) and r.threshold >= 0,
            f"replenishment.threshold must be a non-negative integer, got {show(r.threshold)}")
    if r.horizon_s is not None:
        positive(r.horizon_s, "replenishment.horizon_s", " [s]")


@dataclass(frozen=True)
class Replenishment:
    time: float  # when the segment ended [s]
    matched: int  # nF at that moment
    reason: str  # "threshold" or "horizon"
    pose: np.ndarray  # the pose queried for the new pool


@dataclass(frozen=True)
class Decision:
    """What the supervisor does with one published feature set."""

    action: str  # "wait": nothing usable published; "first": take the first pool; "keep"; "replenish"
    matched: int | None = None  # nF = |ids(S) ∩ ids(S*)|, when the pool was checked
    reason: str = ""  # of a replenishment: "threshold" (nF <= tau) or "horizon" (the segment's time is up)


def decide(features, pool, desired, config: ReplenishmentConfig):
    """The outer loop's rule (eq. 16) for the feature set S (`features`), the current `pool` and its S*
    (`desired`). A replenishment needs more than tau features in S; without them it is tried again on the
    next image."""
    if features.frame < 0 or not features.tracking or len(features) == 0:
        return Decision("wait")
    if pool.index < 0:
        return Decision("first")
    if not config.enabled:
        return Decision("keep")
    matched = len(match(features, desired))
    tau, horizon = config.threshold, config.horizon_s
    short = matched <= tau
    expired = horizon is not None and features.time - pool.time >= horizon - 1e-9
    if (short or expired) and len(features) > tau:
        return Decision("replenish", matched, "threshold" if short else "horizon")
    return Decision("keep", matched)


class ReplenishmentSupervisor(LeafSystem):
    """Applies `decide` on each published feature set, at `rate_hz` offset to when the source publishes.

    .. pydrake_system::

        name: ReplenishmentSupervisor
        input_ports:
        - features
        - pose
        - desired_features
        output_ports:
        - pool

    `features` is S (FeatureSet), `pose` the pose believed at those features'
    image, `desired_features` S* of the current pool (from the generator);
    `pool` is the current FeaturePool. `pools`, `replenishments` and `checks`
    (time, nF) record what it did (diagnostics, not state).
    """

    def __init__(self, config: ReplenishmentConfig, rate_hz, offset=0.0):
        super().__init__()
        self._config = config
        self.pools, self.replenishments, self.checks = [], [], []
        self.features_input = self.DeclareAbstractInputPort("features", AbstractValue.Make(empty_features()))
        self.pose_input = self.DeclareVectorInputPort("pose", 3)
        self.desired_features_input = self.DeclareAbstractInputPort(
            "desired_features", AbstractValue.Make(NO_DESIRED_FEATURES))
        self._pool = self.DeclareAbstractState(AbstractValue.Make(NO_POOL))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._reset)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / rate_hz, offset, self._update)
        self.pool_output = self.DeclareStateOutputPort("pool", self._pool)

    def pool(self, context):
        return context.get_abstract_state(self._pool).get_value()

    def metrics(self, log):
        count, length = len(self.replenishments), log.trajectory.length
        # Trajectory servoing queries the pose only to replenish.
        return {"pools": len(self.pools), "replenishments": count, "replenishments_per_m": count / length,
                "pose_queries_per_m": count / length}

    def _reset(self, context, state):
        self.pools.clear()
        self.replenishments.clear()
        self.checks.clear()
        state.get_mutable_abstract_state(self._pool).set_value(NO_POOL)

    def _take(self, state, features, pose, index):
        pool = pool_from(features, pose, index)
        self.pools.append(pool)
        state.get_mutable_abstract_state(self._pool).set_value(pool)

    def _update(self, context, state):
        features = self.features_input.Eval(context)
        pool = self.pool(context)
        decision = decide(features, pool, self.desired_features_input.Eval(context), self._config)
        t = context.get_time()
        if decision.matched is not None:
            self.checks.append((t, decision.matched))
        if decision.action not in ("first", "replenish"):
            return
        pose = self.pose_input.Eval(context).copy()
        if not np.all(np.isfinite(pose)):  # no pose of this image (out of the pose source's history): next image
            return
        if decision.action == "first":
            self._take(state, features, pose, 0)
        else:
            self.replenishments.append(Replenishment(t, decision.matched, decision.reason, pose))
            self._take(state, features, pose, pool.index + 1)
