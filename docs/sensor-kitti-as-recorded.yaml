# KITTI's HDL-64E read as its files hold it (without the reader's 0.205 deg elevation correction,
# decision 116): the paper's image, +3 .. -25 deg, in which every beam falls in the row that the
# default image (+3.205 .. -24.795 deg) gives it after the correction (decision 118).
# Use: suma run DRIVE --no-kitti-vertical-correction --config docs/sensor-kitti-as-recorded.yaml
sensor:
  preset: kitti_hdl64
  fov_up_deg: 3.0
  fov_down_deg: -25.0
