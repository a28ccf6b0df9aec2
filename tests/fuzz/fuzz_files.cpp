// libFuzzer target over the file readers (fuzz_files_input.hpp says which and what counts as a bug).
#include "fuzz_files_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return suma::fuzz::fuzzFilesInput(data, size);
}
