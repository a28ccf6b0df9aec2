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

/// `text` as a finite double, the whole of it (no leading space, no trailing characters, no nan or
/// inf, not out of range); nullopt otherwise.
std::optional<double> parseFiniteDouble(const std::string& text);

class Args {
 public:
  /// `value_options` take a value; `flags` do not.
  Args(const std::vector<std::string>& argv, std::set<std::string> value_options,
       std::set<std::string> flags);

  bool flag(const std::string& name) const { return flags_set_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string value(const std::string& name, const std::string& fallback) const;
  int intValue(const std::string& name, int fallback) const;
  /// The value as a finite number (all of the text: no trailing characters, no nan or inf);
  /// `fallback` when the option is absent. Otherwise a UsageError naming the option and the text.
  double doubleValue(const std::string& name, double fallback) const;
  /// The value as comma-separated finite numbers (`--origin 49.0,8.4`): exactly `count` of them
  /// where count > 0, at least one otherwise; nullopt when the option is absent. Else a UsageError.
  std::optional<std::vector<double>> doubleList(const std::string& name, std::size_t count = 0) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::vector<std::pair<std::string, std::string>> values_;
  std::set<std::string> flags_set_;
  std::vector<std::string> positionals_;
};

}  // namespace suma::cli
