"""Sensors: ground-truth pose, wheel odometry, the stereo/RGB-D cameras, their frame grabber, and the base
of the systems that turn camera images into features (image_source.py)."""
