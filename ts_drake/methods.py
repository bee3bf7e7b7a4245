"""The tracking methods as data: one record per method, read by the diagram builder and the metrics.

A method is a controller fed by a pose source (pose-based tracking, eq. 14) or
by a feature source (trajectory servoing, eq. 13), plus, for servoing, the pose
that a replenishment queries. Adding a method is one record (`register`) and,
if it needs them, the systems that provide its pose (`diagram.POSE_SOURCES`)
or its control loop (`diagram.CONTROL_LOOPS`); docs/extending.md has a worked
example.
"""

import dataclasses
from dataclasses import dataclass

import yaml

# Where a servo method's S(t) comes from; "ground_truth" is the exact-features variant of any servo method
# (`exact_features`), which a scenario asks for with `servo.features: ground_truth`.
FEATURE_SOURCES = ("slam", "frame_tracker", "ground_truth")


@dataclass(frozen=True)
class Method:
    name: str
    # One line: what the method is.
    summary: str
    # A key of diagram.CONTROL_LOOPS: "pose", PoseTrackingController (eq. 14) on `pose_source`;
    # "servo", TrajectoryServoController (eq. 13) on the features of `feature_source`.
    controller: str
    # Whether it consumes camera images (servo methods need none with `servo.features: ground_truth`).
    needs_images: bool
    # Pose-based: the pose fed back, a key of diagram.POSE_SOURCES ("ground_truth", "odometry", "slam").
    pose_source: str | None = None
    # Servo: where S(t) comes from, one of FEATURE_SOURCES: "slam" (map points with persistent ids),
    # "frame_tracker" (no map) or "ground_truth" (exact projections of wall points, no images).
    feature_source: str | None = None
    # Servo: the pose a replenishment queries, "slam" or "ground_truth" (with exact features: the true pose);
    # None: it never replenishes (its first pool is taken with the feature source's own pose).
    replenish_from: str | None = None
    # Scenario YAML the method implies (TS+'s options of the law, say), layered over the Scenario
    # defaults before the scenario file and text, which still override it; "" for none.
    scenario: str = ""

    @property
    def runs_slam(self):
        return "slam" in (self.pose_source, self.feature_source, self.replenish_from)


METHODS: dict[str, Method] = {}


def exact_features(method: Method) -> Method:
    """A servo method on exact features: S(t) from GroundTruthFeatureSensor, a replenishment (if the method
    replenishes at all) from the true pose, and no images; the law, its options and the supervisor as the
    method has them."""
    return dataclasses.replace(method, feature_source="ground_truth", needs_images=False,
                               replenish_from=None if method.replenish_from is None else "ground_truth")


def method_of(scenario) -> Method:
    """The method a scenario runs: its `method`'s record, or, for a servo method with `servo.features:
    ground_truth`, that record's exact-features variant. The one place where `servo.features` is read."""
    method = METHODS[scenario.method]
    if method.controller == "servo" and scenario.servo.features == "ground_truth":
        return exact_features(method)
    return method


def register(method: Method):
    """Adds (or replaces) a method; its name becomes a valid `method` of a scenario."""
    if method.controller == "pose" and method.pose_source is None:
        raise ValueError(f"method {method.name}: a pose-based method needs a pose_source")
    if method.controller == "servo" and method.feature_source not in FEATURE_SOURCES:
        raise ValueError(f"method {method.name}: feature_source must be one of {', '.join(FEATURE_SOURCES)}")
    implied = yaml.safe_load(method.scenario) if method.scenario else {}
    if not isinstance(implied, dict) or "method" in implied:
        raise ValueError(f"method {method.name}: its scenario must be a YAML mapping of scenario fields other "
                         "than the method")
    METHODS[method.name] = method
    return method


for _method in (
    Method("po", "pose-based tracking on the ground-truth pose", "pose", False, pose_source="ground_truth"),
    Method("ro", "pose-based tracking on wheel odometry", "pose", False, pose_source="odometry"),
    Method("slam", "pose-based tracking on the stereo SLAM estimate", "pose", True, pose_source="slam"),
    Method("ts", "trajectory servoing on the SLAM's tracked map points, replenished from the SLAM pose", "servo",
           True, feature_source="slam", replenish_from="slam"),
    Method("ts_po", "trajectory servoing on the SLAM's tracked map points, replenished from ground truth",
           "servo", True, feature_source="slam", replenish_from="ground_truth"),
    Method("vs_plus", "the TS law on a map-less frame-to-frame tracker, never replenished", "servo", True,
           feature_source="frame_tracker"),
    # TS+: `ts` with the options the ablation's fixed rule chose on development seeds 100-104
    # (docs/ts_plus.md, docs/results/ablation/ablation.md).
    Method("ts_plus", "trajectory servoing with depth weighting, 0.1 s smoothing and the commanded motion prior",
           "servo", True, feature_source="slam", replenish_from="slam",
           scenario="{servo: {weighting: depth, smoothing_s: 0.1}, slam: {motion_prior: commanded}}"),
):
    register(_method)
