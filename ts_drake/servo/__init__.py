"""Trajectory servoing: image Jacobians of point features and (later) the TS law."""
