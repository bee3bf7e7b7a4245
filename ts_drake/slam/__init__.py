"""Feature-based stereo / RGB-D visual SLAM in ORB-SLAM2's modules; all but system.py run without Drake.

    estimator.py      StereoSlam: one call per frame (ORB-SLAM2's System), its config and result
    frontend.py       a frame's features: ORB (orb.py, spread by distribution.py) and stereo matching or
                      depth (stereo_matching.py)
    frame.py          Features: keypoints, descriptors, right coordinates, depths of one frame
    tracking.py       Tracker: the state machine and each frame's pose from the map
    motion_model.py   MotionModel: the pose prediction, constant velocity or the robot's commands
    search.py         projection search and descriptor matching (ORB-SLAM2's ORBmatcher)
    pose_optimization.py  PnP RANSAC and motion-only bundle adjustment
    ground_motion.py  the ground robot's motion check
    relocalisation.py Relocaliser: near the last pose, then place recognition
    local_mapping.py  LocalMapper: the keyframe decision, new points, local BA, culling
    bundle_adjustment.py  GTSAM local bundle adjustment over a window of keyframes
    measurement.py    StereoMeasurementModel: one noise model for tracking and the back end
    map.py            map points with persistent ids, keyframes
    geometry.py, camera_model.py  rigid transforms; the rectified rig and grey images
    evaluation.py     ATE, drift, jumps, time lost, points on walkers (against ground truth)
    frontend_truth.py the front end against rendered depth (for benchmarks and tests)
    system.py         SlamEstimatorSystem: the estimator as a Drake feature source with latency
"""
