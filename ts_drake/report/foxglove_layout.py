"""The Foxglove layout for run.mcap (docs/foxglove_layout.json): the left image with S and S* drawn on
it, the 3D scene, and plots of y~, nF, v and w, built with the foxglove-sdk's layout types.

`ts-drake foxglove-layout` writes the file; a test checks that it is this layout and that it names
only topics and fields the MCAP writer writes.
"""

import json

import foxglove.layouts as fl

IMAGE, ANNOTATIONS, CALIBRATION = "/camera/left/image", "/camera/left/features", "/camera/left/calibration"
PLOTS = (  # (title, [(message path, label, colour)])
    ("lateral error y~ [m]", [("/status.lateral_error_m", "y~", "#e6194b")]),
    ("features", [("/status.nF", "nF (the pool's features still tracked)", "#4363d8"),
                  ("/status.matched", "matched by the law", "#3cb44b")]),
    ("linear velocity [m/s]", [("/control.v", "v", "#f58231"), ("/control.v_desired", "v*", "#911eb4")]),
    ("turn rate [rad/s]", [("/control.w", "w", "#f58231"), ("/control.w_desired", "w*", "#911eb4")]),
)


def _plot(title, series):
    paths = [fl.PlotSeries(value=path, label=label, color=colour, enabled=True, timestamp_method="receiveTime")
             for path, label, colour in series]
    return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=paths, show_legend=True, legend_display="top",
                                                          is_synced=True, x_axis_val="timestamp"))


def layout():
    image = fl.ImagePanel(title="left camera: S (green matched, orange not), S* (blue rings), S -> S*",
                          config=fl.ImageConfig(image_mode=fl.ImageModeConfig(
                              image_topic=IMAGE, calibration_topic=CALIBRATION, synchronize=True,
                              annotations={ANNOTATIONS: fl.ImageAnnotationSettings(visible=True)})))
    scene = fl.ThreeDeePanel(title="world, SLAM map, true / estimated / desired pose", config=fl.ThreeDeeConfig(
        follow_tf="robot", follow_mode="follow-position",
        camera_state=fl.ThreeDeeCameraState(distance=12.0, phi=40.0, perspective=True),
        topics={"/world": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                "/map": fl.BaseRendererPointCloudTopicSettings(visible=True, point_size=2.0),
                "/pose/true": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#3cb44b"),
                "/pose/estimate": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#e6194b"),
                "/pose/desired": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#4363d8")}))
    tracking = fl.StateTransitionsPanel(title="SLAM tracking", config=fl.StateTransitionsConfig(
        paths=[fl.StateTransitionsSeries(value="/status.tracking", label="tracking", enabled=True)], is_synced=True))
    left = fl.SplitContainer(direction="column", items=[fl.SplitItem(proportion=1.2, content=image),
                                                        fl.SplitItem(proportion=1.0, content=scene)])
    plots = [fl.SplitItem(content=_plot(title, series)) for title, series in PLOTS]
    right = fl.SplitContainer(direction="column", items=[*plots, fl.SplitItem(proportion=0.5, content=tracking)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[fl.SplitItem(proportion=1.3, content=left),
                                                                        fl.SplitItem(proportion=1.0, content=right)]))


def layout_json():
    """The layout as the indented JSON of docs/foxglove_layout.json."""
    return json.dumps(json.loads(layout().to_json()), indent=1) + "\n"
