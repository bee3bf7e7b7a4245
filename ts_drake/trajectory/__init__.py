"""Desired trajectories: template paths, Hermite splines, the near-identity tracker, the source system."""
