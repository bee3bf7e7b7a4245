# The main job (./scripts/run): pose-based tracking on ground truth (PO) on the
# long right U-turn. Later issues make this a trajectory-servoing run.
method: po
random_seed: 0
world: corridors
trajectory:
  name: LRU
