"""What a run writes: metrics, TUM trajectories, the tracking plot and the Meshcat replay."""
