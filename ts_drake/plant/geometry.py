"""The robot's and the world's geometry in a SceneGraph, posed from the plant's (x, y, theta).

A MultibodyPlant is used only to parse the SDF models; a PlanarJoint gives the
robot exactly the unicycle plant's three coordinates, and
MultibodyPositionToGeometryPose turns them into geometry poses for the
renderers and Meshcat. The plant itself is never simulated.
"""

from dataclasses import dataclass

from pydrake.geometry import Role, SceneGraph
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PlanarJoint
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from ts_drake import MODELS_DIR

ROBOT_SDF = MODELS_DIR / "robot" / "kobuki_stereo.sdf"


@dataclass
class SceneGeometry:
    scene_graph: SceneGraph
    plant: MultibodyPlant  # parse-only; kept alive for the pose system
    to_pose: MultibodyPositionToGeometryPose  # input: robot (x, y, theta)
    base_frame_id: object  # geometry FrameId of the robot's base_link


def add_scene_geometry(builder, world_sdf):
    scene_graph = builder.AddSystem(SceneGraph())
    scene_graph.set_name("scene_graph")
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    parser.AddModels(str(world_sdf))
    (robot,) = parser.AddModels(str(ROBOT_SDF))
    base = plant.GetBodyByName("base_link", robot)
    plant.AddJoint(PlanarJoint("base_planar", plant.world_frame(), base.body_frame(), [0.0, 0.0, 0.0]))
    plant.Finalize()
    _hide_ceilings_from_illustration(scene_graph, plant)
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    to_pose.set_name("robot_geometry_pose")
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
    return SceneGeometry(scene_graph, plant, to_pose, plant.GetBodyFrameIdOrThrow(base.index()))


def _hide_ceilings_from_illustration(scene_graph, plant):
    """Visuals named "ceiling" stay visible to the cameras but not to Meshcat."""
    inspector = scene_graph.model_inspector()
    for geometry_id in inspector.GetAllGeometryIds(Role.kIllustration):
        if inspector.GetName(geometry_id).split("::")[-1] == "ceiling":
            scene_graph.RemoveRole(plant.get_source_id(), geometry_id, Role.kIllustration)
