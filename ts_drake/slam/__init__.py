"""Feature-based stereo / RGB-D visual SLAM in the spirit of ORB-SLAM2, its estimator usable without Drake.

    frontend.py   ORB with spatial bucketing, stereo matching along rows, depth
    map.py        map points with persistent ids, keyframes
    tracking.py   projection search, PnP RANSAC + refinement, relocalisation
    backend.py    GTSAM local bundle adjustment over a window of keyframes
    estimator.py  StereoSlam: one call per frame
    camera_model.py  the rectified rig (made from the scenario's camera) and grey images
    system.py     SlamEstimatorSystem: the estimator as a Drake feature source with latency
"""
