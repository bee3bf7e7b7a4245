method: ts_po
random_seed: 0
world: corridors
trajectory:
  name: LRU
  waypoints: []
  start_pose: []
  speed: 0.3
  sample_period: 0.01
  near_identity:
    c_p: 0.5
    c_d: 30.0
    c_lambda: 1.0
    epsilon: 0.05
    lambda0: 0.1
    v_max: 2.0
    w_max: 0.5
    a_max: 0.55
    wdot_max: 1.78
    time_step: 0.002
plant:
  time_step: 0.005
  velocity_time_constant: 0.1
  wheel_separation: 0.23
  wheel_radius: 0.035
  slip_std: 0.015
  slip_correlation_time: 0.3
camera:
  mode: stereo
  enabled: auto
  rate_hz: 30.0
  width: 320
  height: 240
  hfov_deg: 80.0
  principal_point: []
  baseline: 0.07
  mount_xyz: [0.1, 0.0, 0.3]
  mount_rpy_deg: [0.0, 0.0, 0.0]
  near: 0.1
  far: 20.0
  pixel_noise_std: 0.0
  renderer: vtk
ground_truth:
  rate_hz: 100.0
  position_noise_m: 0.0
  yaw_noise_rad: 0.0
odometry:
  rate_hz: 50.0
  encoder_noise: 0.05
  wheel_radius_error: 0.001
  wheel_separation_error: 0.005
slam:
  latency: 0.028
  estimator:
    frontend:
      n_features: 800
      scale_factor: 1.15
      n_levels: 12
      fast_threshold: 12
      candidates_per_feature: 5
      duplicate_px: 1.5
      stereo_row_tolerance: 2.0
      stereo_max_hamming: 75
      min_depth: 0.25
      max_depth: 20.0
      refine_half_window: 7
      refine_max_row_drift: 0.5
      refine_max_shift: 3.0
      refine_max_round_trip: 0.2
      refine_check_half_window: 3
      refine_max_window_disagreement: 0.5
    backend:
      enabled: true
      window: 6
      iterations: 8
      pixel_sigma: 1.0
      disparity_sigma: 0.15
      huber_k: 2.447
    search_radius_px: 15.0
    refine_radius_px: 4.0
    max_hamming: 80
    inlier_threshold_px: 2.5
    min_tracked: 25
    min_initial_points: 60
    keyframe_ratio: 0.7
    keyframe_min_tracked: 60
    keyframe_min_interval: 3
    keyframe_max_interval: 15
    keyframe_close_tracked: 100
    keyframe_close_new: 70
    close_depth_m: 7.0
    keyframe_target_points: 250
    lost_extrapolation_s: 0.5
    relocalise_radius_m: 6.0
    relocalise_globally: true
    relocalise_ratio: 0.8
    relocalise_candidates: 3
    relocalise_neighbours: 5
    ground_motion_check: true
    ground_motion_sigma_m: 0.003
    ground_motion_sigma_deg: 0.3
    ground_motion_gate_px: 5.0
  motion_prior: constant_velocity
frame_tracker:
  frontend:
    n_features: 800
    scale_factor: 1.15
    n_levels: 12
    fast_threshold: 12
    candidates_per_feature: 5
    duplicate_px: 1.5
    stereo_row_tolerance: 2.0
    stereo_max_hamming: 75
    min_depth: 0.25
    max_depth: 20.0
    refine_half_window: 7
    refine_max_row_drift: 0.5
    refine_max_shift: 3.0
    refine_max_round_trip: 0.2
    refine_check_half_window: 3
    refine_max_window_disagreement: 0.5
  search_radius_px: 15.0
  max_hamming: 64
  inlier_threshold_px: 2.5
  latency: 0.028
pose_controller:
  k_theta: 1.0
  k_y: 1.0
  k_x: 0.0
servo:
  feedforward: true
  min_features: 2
  features: tracker
  ground_truth_points: 3000
  linear_velocity: false
  max_linear_velocity: 0.7
  weighting: none
  smoothing_s: 0.0
  latency_compensation: false
replenishment:
  enabled: true
  threshold: 10
disturbances:
  frame_drop_prob: 0.0
  latency_spike_prob: 0.0
  latency_spike_s: 0.1
  blackouts: []
  exposure_gain_std: 0.0
  motion_blur: false
  exposure_s: 0.01
  calibration_error_pct: 0.0
  walkers: 0
  textureless: []
  slip_patches: []
failure:
  max_position_error_m: 2.0
  min_wall_distance_m: 0.2
  max_servo_loss_s: 1.0
  max_slam_lost_s: 2.0
outputs:
  replay: false
  replay_rate_hz: 10.0
  plots: false
  log_period: 0.01
  mcap: false
