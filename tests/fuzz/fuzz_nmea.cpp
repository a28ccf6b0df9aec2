// libFuzzer target over the live driver's NMEA source (fuzz_nmea_input.hpp says what counts as a bug).
// Seeds: the real NMEA logs of ../shared/data/real_sensor_captures.tar.xz (tools/fuzz.sh).
#include "fuzz_nmea_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return suma::fuzz::fuzzNmeaInput(data, size);
}
