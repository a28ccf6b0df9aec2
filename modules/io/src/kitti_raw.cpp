// placeholder: being written (issue 3)
#include "sources.hpp"
#include "suma/core/errors.hpp"

std::unique_ptr<suma::io::ScanSource> suma::io::detail::openKittiRaw(const std::string& path, const SourceOptions&) {
  throw InputError(path, InputError::kNoFrame, "not supported yet");
}
