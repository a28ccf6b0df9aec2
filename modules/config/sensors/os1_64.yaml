# Ouster OS1-64 Gen 1 in 1024 x 10 mode
sensor:
  name: os1_64
  width: 1024
  height: 64
  fov_up_deg: 16.9
  fov_down_deg: -16.9
  min_range_m: 0.5
  max_range_m: 75.0
