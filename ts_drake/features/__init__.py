"""Tracked image features S(t): the SLAM map's, a map-less frame-to-frame tracker's (VS+), or exact ones."""
