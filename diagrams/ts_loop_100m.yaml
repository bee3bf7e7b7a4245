# The performance benchmark's long run (ts-drake bench-perf): trajectory servoing on three laps
# of a 10 x 8 m loop in the NE room, about 100 m, to see whether per-frame cost and memory
# grow with the map and the trial (they must not).
method: ts
trajectory:
  name: custom
  # One lap, counter-clockwise, in the start frame: [x m, y m, yaw deg]; repeated three times.
  waypoints: [[0, 0, 0], [8, 0, 0], [9.5, 1.5, 90], [9.5, 5.5, 90], [8, 7, 180], [0, 7, 180],
              [-1.5, 5.5, 270], [-1.5, 1.5, 270], [0, 0, 360], [8, 0, 360], [9.5, 1.5, 450],
              [9.5, 5.5, 450], [8, 7, 540], [0, 7, 540], [-1.5, 5.5, 630], [-1.5, 1.5, 630],
              [0, 0, 720], [8, 0, 720], [9.5, 1.5, 810], [9.5, 5.5, 810], [8, 7, 900], [0, 7, 900],
              [-1.5, 5.5, 990], [-1.5, 1.5, 990], [0, 0, 1080]]
  start_pose: [3.5, 5.0, 0]
outputs:
  replay: false
