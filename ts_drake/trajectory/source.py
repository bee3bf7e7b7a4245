"""TrajectorySource: outputs the desired pose and twist at the simulation time."""

from pydrake.systems.framework import LeafSystem

from ts_drake.trajectory.desired import DesiredTrajectory


class TrajectorySource(LeafSystem):
    """The desired trajectory at the simulation time: g*(t) = (x, y, theta) and (v*(t), w*(t)).

    .. pydrake_system::

        name: TrajectorySource
        output_ports:
        - desired_pose
        - desired_twist
    """

    def __init__(self, trajectory: DesiredTrajectory):
        super().__init__()
        self.trajectory = trajectory
        self.pose_output = self.DeclareVectorOutputPort(
            "desired_pose", 3, lambda context, out: out.SetFromVector(trajectory.pose(context.get_time())),
            prerequisites_of_calc={self.time_ticket()})
        self.twist_output = self.DeclareVectorOutputPort(
            "desired_twist", 2, lambda context, out: out.SetFromVector(trajectory.twist(context.get_time())),
            prerequisites_of_calc={self.time_ticket()})
