"""The Foxglove / Lichtblick layout for run.mcap (docs/foxglove_layout.json), in the format the apps'
*Import from file* reads and *Export* writes: `configById` (each panel's config by its id, `TYPE!name`),
`layout` (a react-mosaic tree of those ids: `{direction, first, second, splitPercentage}`),
`globalVariables`, `userNodes` and `playbackConfig`.

The panels: the left image with S and S* drawn on it, the 3D scene following the robot, plots of y~,
nF and the matched features, v against v*, w against w*, and the SLAM's tracking status. The image panel
is `ImageViewPanel`, the type that draws image annotations in Foxglove Studio 1.48 and that Lichtblick
and later Foxglove versions migrate, annotations and synchronisation included, to their `Image` panel on
import. `ts-drake foxglove-layout` writes the file; tests/test_foxglove_layout.py checks every panel type,
key and value against the app's own published code (@foxglove/studio-base 1.48.0, tests/data/) and every
topic and field against a run's log.
"""

import json

IMAGE, ANNOTATIONS, CALIBRATION = "/camera/left/image", "/camera/left/features", "/camera/left/calibration"
# The user-set panel title: Foxglove's key and Lichtblick's (each app ignores the other's).
TITLE_KEYS = ("foxglovePanelTitle", "lichtblickPanelTitle")
PLOTS = (  # (panel name, title, [(message path, label, colour)])
    ("lateral-error", "lateral error y~ [m]", [("/status.lateral_error_m", "y~", "#e6194b")]),
    ("features", "features", [("/status.nF", "nF (the pool's features still tracked)", "#4363d8"),
                              ("/status.matched", "matched by the law", "#3cb44b")]),
    ("linear-velocity", "linear velocity [m/s]", [("/control.v", "v", "#f58231"),
                                                  ("/control.v_desired", "v*", "#911eb4")]),
    ("turn-rate", "turn rate [rad/s]", [("/control.w", "w", "#f58231"), ("/control.w_desired", "w*", "#911eb4")]),
)
IMAGE_TITLE = "left camera: S (green matched, orange not), S* (blue rings), S -> S* x10 (magenta)"
SCENE_TITLE = "world, SLAM map, true / estimated / desired pose"


def _titled(title, config):
    return {**config, **dict.fromkeys(TITLE_KEYS, title)}


def image_panel():
    """The legacy image panel's config: the image, its annotations, drawn only with the image they belong to."""
    return _titled(IMAGE_TITLE, {"cameraTopic": IMAGE, "enabledMarkerTopics": [ANNOTATIONS], "synchronize": True,
                                 "transformMarkers": False, "mode": "fit"})


def scene_panel():
    """The 3D panel: following the robot's position, the walls, the map and the three poses as arrows."""
    def pose(colour):
        return {"visible": True, "type": "arrow", "color": colour, "arrowScale": [1.0, 0.15, 0.15]}

    return _titled(SCENE_TITLE, {
        "cameraState": {"distance": 12.0, "perspective": True, "phi": 40.0, "thetaOffset": 0.0,
                        "target": [0.0, 0.0, 0.0], "targetOffset": [0.0, 0.0, 0.0],
                        "targetOrientation": [0.0, 0.0, 0.0, 1.0], "fovy": 45.0, "near": 0.5, "far": 5000.0},
        "followTf": "robot", "followMode": "follow-position",
        "scene": {}, "transforms": {}, "layers": {},
        "topics": {"/world": {"visible": True},
                   "/map": {"visible": True, "pointSize": 2.0, "pointShape": "circle", "colorMode": "flat",
                            "flatColor": "#8c8c8c"},
                   "/pose/true": pose("#3cb44b"), "/pose/estimate": pose("#e6194b"), "/pose/desired": pose("#4363d8")},
    })


def plot_panel(title, series):
    paths = [{"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label, "color": colour}
             for path, label, colour in series]
    return _titled(title, {"paths": paths, "showLegend": True, "legendDisplay": "top", "showXAxisLabels": True,
                           "showYAxisLabels": True, "isSynced": True, "xAxisVal": "timestamp"})


def tracking_panel():
    return _titled("SLAM tracking", {"paths": [{"value": "/status.tracking", "label": "tracking", "enabled": True,
                                                "timestampMethod": "receiveTime"}], "isSynced": True})


def _stack(direction, ids, shares):
    """A mosaic tree of `ids` side by side (`row`) or one over another (`column`), each its share of the space."""
    if len(ids) == 1:
        return ids[0]
    return {"direction": direction, "first": ids[0], "second": _stack(direction, ids[1:], shares[1:]),
            "splitPercentage": round(100.0 * shares[0] / sum(shares), 2)}


def layout():
    """The layout as the apps export it (a dict)."""
    image, scene, tracking = "ImageViewPanel!camera", "3D!scene", "StateTransitions!tracking"
    plots = {f"Plot!{name}": plot_panel(title, series) for name, title, series in PLOTS}
    config = {image: image_panel(), scene: scene_panel(), **plots, tracking: tracking_panel()}
    left = _stack("column", [image, scene], [1.2, 1.0])
    right = _stack("column", [*plots, tracking], [1.0] * len(plots) + [0.5])
    return {"configById": config, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1.0},
            "layout": _stack("row", [left, right], [1.3, 1.0])}


def layout_json():
    """The layout as the indented JSON of docs/foxglove_layout.json."""
    return json.dumps(layout(), indent=1) + "\n"
