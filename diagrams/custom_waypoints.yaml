# A user path: waypoints [x m, y m, yaw deg] in the start frame, started in the corridor.
method: po
trajectory:
  name: custom
  waypoints: [[0, 0, 0], [3, 0.5, 20], [6, 0, -20]]
  start_pose: [-8, 0, 0]
