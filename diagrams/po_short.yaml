# PO on the short straight, without rendering: the quickest closed loop.
method: po
trajectory:
  name: SS
