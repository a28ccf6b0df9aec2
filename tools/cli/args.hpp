#pragma once
// A small command-line parser: `--name value`, `--name=value`, `--flag`, positionals. Every option
// a subcommand does not ask for is an error (no silently ignored typos).
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace suma::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  /// `value_options` take a value; `flags` do not.
  Args(const std::vector<std::string>& argv, std::set<std::string> value_options,
       std::set<std::string> flags);

  bool flag(const std::string& name) const { return flags_set_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string value(const std::string& name, const std::string& fallback) const;
  int intValue(const std::string& name, int fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::vector<std::pair<std::string, std::string>> values_;
  std::set<std::string> flags_set_;
  std::vector<std::string> positionals_;
};

}  // namespace suma::cli
