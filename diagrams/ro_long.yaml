# Pose-based control on drifting wheel odometry (RO) on the long zig-zag.
method: ro
trajectory:
  name: LZZ
