# A VLP-16 read through MRPT 2.5.8's decoder (suma driver --velodyne-udp / --velodyne-pcap): it
# keeps the first of the two firing sequences of each 32-return block (SCANS_PER_FIRING = 16), so a
# rotation has ~900 columns of 0.4 deg, not 1800. Use: suma odometry --config docs/sensor-vlp16-mrpt.yaml
sensor:
  preset: vlp16
  width: 900
