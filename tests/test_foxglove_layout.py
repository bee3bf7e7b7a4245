"""docs/foxglove_layout.json against the app's own published code (Foxglove Studio 1.48.0's panel registry and
config types, tests/foxglove_reference.py), not only against our builder: the format *Import from file* reads,
every panel type registered, every key one its panel's config type declares, every literal one of its union.
tests/test_mcap_log.py checks that a run's log gives every panel data."""

import json

import foxglove_reference as ref
import pytest
from cli_helpers import ROOT

from ts_drake.report.foxglove_layout import TITLE_KEYS, layout_json

# The config type of each panel type the layout uses, as the app names it.
CONFIG_TYPES = {"ImageViewPanel": "Config", "3D": "RendererConfig", "Plot": "PlotConfig",
                "StateTransitions": "StateTransitionConfig"}


@pytest.fixture(scope="module")
def layout():
    return json.loads((ROOT / "docs" / "foxglove_layout.json").read_text())


def _leaves(node):
    if isinstance(node, str):
        return [node]
    return [*_leaves(node["first"]), *_leaves(node["second"])]


def _within(config, type_name, where):
    """Every key of `config` is a field of `type_name`; returns the fields' types."""
    declared = ref.fields(type_name)
    unknown = set(config) - set(declared) - set(TITLE_KEYS)
    assert not unknown, f"{where}: {sorted(unknown)} are not fields of {type_name} ({sorted(declared)})"
    return declared


def _literal(value, type_text, where):
    values = ref.literals(type_text)
    assert value in values, f"{where}: {value!r} is not one of {sorted(values)}"


def test_the_committed_layout_is_the_builders():
    assert (ROOT / "docs" / "foxglove_layout.json").read_text() == layout_json(), \
        "docs/foxglove_layout.json is stale: run ts-drake foxglove-layout"


def test_it_is_the_exported_layout_format_with_a_mosaic_tree_of_its_panels(layout):
    assert set(layout) == set(ref.fields("LayoutData")) - {"savedProps"}  # savedProps: the deprecated name
    assert set(layout["playbackConfig"]) <= set(ref.fields("PlaybackConfig")) and layout["playbackConfig"]["speed"] > 0

    def walk(node, where):
        if isinstance(node, str):
            return
        assert set(node) <= set(ref.fields("MosaicParent")) and {"direction", "first", "second"} <= set(node), where
        _literal(node["direction"], ref.fields("MosaicParent")["direction"], where)
        assert 0 < node.get("splitPercentage", 50) < 100, where
        walk(node["first"], where + ".first")
        walk(node["second"], where + ".second")

    walk(layout["layout"], "layout")
    ids = _leaves(layout["layout"])
    assert sorted(ids) == sorted(layout["configById"]) and len(set(ids)) == len(ids) == 7


def test_every_panel_type_is_one_the_app_registers_with_a_config_it_declares(layout):
    assert ref.panel_title_key() in TITLE_KEYS  # the app's key for a panel's title (Lichtblick's is the other)
    types = set()
    for panel_id, config in layout["configById"].items():
        panel_type, _, name = panel_id.partition("!")  # the app's getPanelIdForType: TYPE!suffix
        assert panel_type in ref.panel_types() and name, panel_id
        types.add(panel_type)
        declared = _within(config, CONFIG_TYPES[panel_type], panel_id)
        assert all(config[key] for key in TITLE_KEYS), panel_id
        if panel_type in ("Plot", "StateTransitions"):
            path_type = "PlotPath" if panel_type == "Plot" else "StateTransitionPath"
            for i, path in enumerate(config["paths"]):
                path_fields = _within(path, path_type, f"{panel_id}.paths[{i}]")
                _literal(path["timestampMethod"], path_fields["timestampMethod"], f"{panel_id}.paths[{i}]")
        if panel_type == "Plot":
            _literal(config["legendDisplay"], declared["legendDisplay"], panel_id)
            _literal(config["xAxisVal"], "PlotXAxisVal", panel_id)
    assert types == set(CONFIG_TYPES)


def test_the_3d_panel_follows_the_robot_and_styles_each_topic_with_its_settings(layout):
    (config,) = [c for i, c in layout["configById"].items() if i.startswith("3D!")]
    declared = ref.fields("RendererConfig")
    _literal(config["followMode"], declared["followMode"], "followMode")
    assert config["followTf"] == "robot"
    _within(config["cameraState"], "CameraState", "cameraState")
    assert set(config["cameraState"]) == set(ref.fields("CameraState"))  # whole: the app does not merge it
    settings = {"/world": "LayerSettingsEntity", "/map": "LayerSettingsPointClouds", "/pose/true": "LayerSettingsPose",
                "/pose/estimate": "LayerSettingsPose", "/pose/desired": "LayerSettingsPose"}
    assert set(config["topics"]) == set(settings)
    for topic, setting in settings.items():
        fields = _within(config["topics"][topic], setting, topic)
        assert config["topics"][topic]["visible"] is True
        for key in ("type", "pointShape", "colorMode"):
            if key in config["topics"][topic]:
                _literal(config["topics"][topic][key], fields[key], f"{topic}.{key}")


def test_the_image_panel_draws_the_annotations_only_on_their_own_image(layout):
    (config,) = [c for i, c in layout["configById"].items() if i.startswith("ImageViewPanel!")]
    assert config["cameraTopic"] == "/camera/left/image"
    assert config["enabledMarkerTopics"] == ["/camera/left/features"] and config["synchronize"] is True
    _literal(config["mode"], "ZoomMode", "mode")
