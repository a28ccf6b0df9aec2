#pragma once
// KITTI velodyne scans: float32 x, y, z, reflectance per point, little-endian, no header.
#include <cstdint>
#include <string>
#include <vector>

#include "suma/core/errors.hpp"
#include "suma/core/scan.hpp"

namespace suma::io {

/// Reads one .bin scan. Throws InputError naming the file and `frame` when the size is not a
/// multiple of 16 bytes or a coordinate is NaN/Inf. An empty file gives an empty scan.
Scan readKittiBin(const std::string& path, std::int64_t frame = InputError::kNoFrame);

/// Writes a scan in the same format (bit-exact round trip).
void writeKittiBin(const std::string& path, const Scan& scan);

/// The *.bin files of a directory, sorted by name. Throws InputError if the directory is missing.
std::vector<std::string> listKittiBins(const std::string& dir);

/// "2.5.8": the MRPT library this build links.
std::string mrptVersion();

}  // namespace suma::io
