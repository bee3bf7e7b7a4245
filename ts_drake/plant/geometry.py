"""The robot's and the world's geometry in a SceneGraph, posed from the plant's (x, y, theta).

A MultibodyPlant is used only to parse the SDF models; a PlanarJoint gives the
robot exactly the unicycle plant's three coordinates, and
MultibodyPositionToGeometryPose turns them into geometry poses for the
renderers and Meshcat. The plant itself is never simulated. Walkers (a
disturbance) are more planar bodies, posed from the time by `ScenePositions`.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Role, SceneGraph
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PlanarJoint
from pydrake.systems.framework import LeafSystem
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from ts_drake import MODELS_DIR

ROBOT_SDF = MODELS_DIR / "robot" / "kobuki_stereo.sdf"


@dataclass
class SceneGeometry:
    scene_graph: SceneGraph
    plant: MultibodyPlant  # parse-only; kept alive for the pose system
    to_pose: MultibodyPositionToGeometryPose  # input: the plant's positions
    base_frame_id: object  # geometry FrameId of the robot's base_link
    robot_pose_input: object  # where the robot's (x, y, theta) goes in


class ScenePositions(LeafSystem):
    """The parse-only plant's positions: the robot's pose from its input, each walker's from the time.

    .. pydrake_system::

        name: ScenePositions
        input_ports:
        - robot_pose
        output_ports:
        - positions
    """

    def __init__(self, nq, robot_start, walkers):
        super().__init__()
        self._nq, self._robot, self._walkers = nq, robot_start, walkers  # walkers: [(position start, path)]
        self.robot_pose_input = self.DeclareVectorInputPort("robot_pose", 3)
        self.positions_output = self.DeclareVectorOutputPort("positions", nq, self._calc)

    def _calc(self, context, out):
        q = np.zeros(self._nq)
        q[self._robot:self._robot + 3] = self.robot_pose_input.Eval(context)
        for start, path in self._walkers:
            q[start:start + 3] = path.pose(context.get_time())
        out.SetFromVector(q)


def add_scene_geometry(builder, world_sdf, walkers=(), walker_sdf=None):
    """The world, the robot and the `walkers` in a SceneGraph: one model of `walker_sdf` (a body named
    "body") per walker, posed by the walker's `pose(t)` (e.g. ts_drake.world.walkers.WalkerPath)."""
    scene_graph = builder.AddSystem(SceneGraph())
    scene_graph.set_name("scene_graph")
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    parser.AddModels(str(world_sdf))
    (robot,) = parser.AddModels(str(ROBOT_SDF))
    base = plant.GetBodyByName("base_link", robot)
    robot_joint = plant.AddJoint(PlanarJoint("base_planar", plant.world_frame(), base.body_frame(), [0.0] * 3))
    walker_joints = []
    if walkers:
        parser.SetAutoRenaming(True)
        for i in range(len(walkers)):
            (model,) = parser.AddModels(str(walker_sdf))
            body = plant.GetBodyByName("body", model)
            walker_joints.append(plant.AddJoint(PlanarJoint(f"walker{i}_planar", plant.world_frame(),
                                                            body.body_frame(), [0.0] * 3)))
    plant.Finalize()
    _hide_ceilings_from_illustration(scene_graph, plant)
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    to_pose.set_name("robot_geometry_pose")
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
    robot_pose_input = to_pose.get_input_port()
    if walkers:
        positions = builder.AddSystem(ScenePositions(plant.num_positions(), robot_joint.position_start(),
                                                     [(j.position_start(), w) for j, w in zip(walker_joints,
                                                                                              walkers)]))
        positions.set_name("scene_positions")
        builder.Connect(positions.positions_output, to_pose.get_input_port())
        robot_pose_input = positions.robot_pose_input
    return SceneGeometry(scene_graph, plant, to_pose, plant.GetBodyFrameIdOrThrow(base.index()), robot_pose_input)


def _hide_ceilings_from_illustration(scene_graph, plant):
    """Visuals named "ceiling" stay visible to the cameras but not to Meshcat."""
    inspector = scene_graph.model_inspector()
    for geometry_id in inspector.GetAllGeometryIds(Role.kIllustration):
        if inspector.GetName(geometry_id).split("::")[-1] == "ceiling":
            scene_graph.RemoveRole(plant.get_source_id(), geometry_id, Role.kIllustration)
