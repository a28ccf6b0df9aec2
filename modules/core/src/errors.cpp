#include "suma/core/errors.hpp"

namespace suma {

namespace {
std::string describe(const std::string& file, std::int64_t frame, const std::string& what) {
  std::string msg = file;
  if (frame != InputError::kNoFrame) msg += " (frame " + std::to_string(frame) + ")";
  return msg + ": " + what;
}
}  // namespace

InputError::InputError(std::string file, std::int64_t frame, const std::string& what)
    : Error(describe(file, frame, what)), file_(std::move(file)), frame_(frame) {}

}  // namespace suma
