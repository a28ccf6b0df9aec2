# Velodyne VLP-16 (Puck), 0.2 deg azimuth at 10 Hz
sensor:
  name: vlp16
  width: 1800
  height: 16
  fov_up_deg: 16.0
  fov_down_deg: -16.0
  min_range_m: 0.5
  max_range_m: 75.0
