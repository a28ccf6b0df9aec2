# Live sensors through MRPT's own drivers (libmrpt-hwdrivers: CVelodyneScanner, the NMEA parser of
# CGPSInterface, CSerialPort). Linked only by the `suma-hwdriver` binary: libmrpt-hwdrivers pulls
# in ~330 shared libraries (OpenCV, FFmpeg, wxWidgets, GDAL...), 0.4 s at every start of a binary
# that links it, so `suma` itself does not (docs/decisions.md 77).
find_package(mrpt-hwdrivers REQUIRED)
suma_add_module(hwdrivers
  SOURCES src/velodyne_source.cpp src/nmea_source.cpp
  PUBLIC_DEPS suma::core suma::io
  PRIVATE_DEPS suma::geo mrpt::hwdrivers)
