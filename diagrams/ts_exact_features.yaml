# Trajectory servoing with exact features (ground-truth projections of points on the walls,
# no rendering, no SLAM): the law and the feature-trajectory generator on their own (~3 s).
method: ts
trajectory:
  name: STT
servo:
  features: ground_truth
