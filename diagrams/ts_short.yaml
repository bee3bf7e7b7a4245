# Trajectory servoing on the SLAM's tracked map points along the short turn+turn (STT),
# with the authors' short-path gain. Renders the stereo pair and runs SLAM (~1 min).
method: ts
trajectory:
  name: STT
servo:
  gain: 7.0
