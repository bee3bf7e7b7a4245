# VS+: the TS law on a map-less frame-to-frame stereo tracker along the short straight.
# It loses its features within about half a metre and the run stops as failed.
method: vs_plus
trajectory:
  name: SS
