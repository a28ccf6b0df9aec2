# libFuzzer targets (tools/fuzz.sh builds them in build-fuzz with clang and runs each for N minutes).
add_executable(fuzz_ipc fuzz_ipc.cpp)
target_link_libraries(fuzz_ipc PRIVATE suma::ipc)
add_executable(fuzz_kitti_text fuzz_kitti_text.cpp)
# The KITTI text parsers are io's internals (modules/io/src), fuzzed directly.
target_include_directories(fuzz_kitti_text PRIVATE ${PROJECT_SOURCE_DIR}/modules/io/src)
target_link_libraries(fuzz_kitti_text PRIVATE suma::io)
# The readers of user files that take paths (.bin, times, trajectories, gnss.csv, the YAML configs).
add_executable(fuzz_files fuzz_files.cpp)
target_link_libraries(fuzz_files PRIVATE suma::io suma::config)
# suma's MRPT rawlog reader (io::openSource on a .rawlog); MRPT itself only to write the seeds.
find_package(MRPT 2.5 REQUIRED COMPONENTS obs)
add_executable(fuzz_rawlog fuzz_rawlog.cpp)
target_link_libraries(fuzz_rawlog PRIVATE suma::io mrpt::obs)
# The live driver's NMEA source (suma's line reading and epochs around MRPT's CGPSInterface parser).
add_executable(fuzz_nmea fuzz_nmea.cpp)
target_link_libraries(fuzz_nmea PRIVATE suma::hwdrivers)
foreach(t fuzz_ipc fuzz_kitti_text fuzz_files fuzz_rawlog fuzz_nmea)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  suma_set_warnings(${t})
endforeach()
