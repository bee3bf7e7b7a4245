"""Sensors: ground-truth pose, wheel odometry, the stereo/RGB-D cameras and their frame grabber."""
