# The main job (./scripts/run): trajectory servoing on the SLAM's tracked map points along the
# long right U-turn (LRU, ~25 m), replenishing its feature pool from the SLAM pose. Renders the
# stereo pair at 640x480, 30 Hz; writes metrics, plots and the Meshcat replay.
method: ts
random_seed: 0
world: corridors
trajectory:
  name: LRU
