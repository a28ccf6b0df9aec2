# Ouster OS1-128 in 1024 x 10 mode
sensor:
  name: os1_128
  width: 1024
  height: 128
  fov_up_deg: 22.7
  fov_down_deg: -22.7
  min_range_m: 0.5
  max_range_m: 75.0
