#pragma once
// Typed errors. Setup, configuration and I/O throw these; the per-scan path reports outcomes in its
// results instead. Messages say what went wrong, where, and what to do.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace suma {

/// Base of every error the project throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Invalid configuration: unknown key, value out of range, unknown preset.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// Bad input data. Carries the file and, where it applies, the frame (scan index).
class InputError : public Error {
 public:
  static constexpr std::int64_t kNoFrame = -1;
  InputError(std::string file, std::int64_t frame, const std::string& what);
  const std::string& file() const { return file_; }
  std::int64_t frame() const { return frame_; }

 private:
  std::string file_;
  std::int64_t frame_;
};

}  // namespace suma
