#include <mrpt/version.h>

#include "suma/io/kitti_bin.hpp"

std::string suma::io::mrptVersion() {
  const std::string s = MRPT_version_str;  // "MRPT 2.5.8"
  const auto space = s.find(' ');
  return space == std::string::npos ? s : s.substr(space + 1);
}
