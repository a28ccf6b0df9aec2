#pragma once
// Factories of the concrete scan sources (internal to io; users call openSource()).
#include <memory>
#include <string>

#include "suma/io/scan_source.hpp"

namespace suma::io::detail {

std::unique_ptr<ScanSource> openKittiOdometry(const std::string& dir, const SourceOptions& options);
std::unique_ptr<ScanSource> openKittiRaw(const std::string& dir, const SourceOptions& options);
std::unique_ptr<ScanSource> openRawlog(const std::string& path, const SourceOptions& options);

}  // namespace suma::io::detail
