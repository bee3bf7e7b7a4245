"""Feature-based stereo / RGB-D visual SLAM in the spirit of ORB-SLAM2, usable without Drake.

    frontend.py   ORB with spatial bucketing, stereo matching along rows, depth
    map.py        map points with persistent ids, keyframes
    tracking.py   projection search, PnP RANSAC + refinement, relocalisation
    backend.py    GTSAM local bundle adjustment over a window of keyframes
    estimator.py  StereoSlam: one call per frame
"""
