"""Feature-based stereo / RGB-D visual SLAM in the spirit of ORB-SLAM2, its estimator usable without Drake.

    orb.py        ORB features spread per pyramid level as ORB-SLAM2 spreads them
    frontend.py   stereo matching along rows (with a depth-edge check), depth
    frontend_truth.py  the front end against rendered depth (for benchmarks and tests)
    map.py        map points with persistent ids, keyframes
    tracking.py   projection search, PnP RANSAC + refinement, relocalisation
    backend.py    GTSAM local bundle adjustment over a window of keyframes
    estimator.py  StereoSlam: one call per frame
    camera_model.py  the rectified rig (made from the scenario's camera) and grey images
    system.py     SlamEstimatorSystem: the estimator as a Drake feature source with latency
"""
