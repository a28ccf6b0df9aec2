# libFuzzer targets (clang; docs/reliability.md): configured by tools/fuzz.sh with -DSUMA_FUZZ=ON,
# which builds every library with -fsanitize=fuzzer-no-link,address,undefined.
add_executable(fuzz_lcm fuzz_lcm.cpp)
target_link_libraries(fuzz_lcm PRIVATE suma::ipc)
add_executable(fuzz_files fuzz_files.cpp)
target_link_libraries(fuzz_files PRIVATE suma::io suma::config)
foreach(t fuzz_lcm fuzz_files)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
