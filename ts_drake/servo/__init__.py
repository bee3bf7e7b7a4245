"""Trajectory servoing: image Jacobians, desired feature trajectories, the TS law and its systems."""
