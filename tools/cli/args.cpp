#include "args.hpp"

namespace suma::cli {

Args::Args(const std::vector<std::string>& argv, std::set<std::string> value_options,
           std::set<std::string> flags) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() < 2 || a.compare(0, 2, "--") != 0) {
      positionals_.push_back(a);
      continue;
    }
    std::string name = a, val;
    const auto eq = a.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      name = a.substr(0, eq);
      val = a.substr(eq + 1);
    }
    if (flags.count(name)) {
      if (inline_value) throw UsageError("option " + name + " takes no value");
      flags_set_.insert(name);
    } else if (value_options.count(name)) {
      if (!inline_value) {
        if (i + 1 >= argv.size()) throw UsageError("option " + name + " needs a value");
        val = argv[++i];
      }
      values_.emplace_back(name, val);
    } else {
      throw UsageError("unknown option " + name + " (see --help)");
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  std::optional<std::string> out;
  for (const auto& kv : values_) {
    if (kv.first == name) out = kv.second;  // the last one wins
  }
  return out;
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

int Args::intValue(const std::string& name, int fallback) const {
  const auto v = value(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const int x = std::stoi(*v, &used);
    if (used != v->size()) throw std::invalid_argument(*v);
    return x;
  } catch (const std::exception&) {
    throw UsageError("option " + name + " expects an integer, got '" + *v + "'");
  }
}

}  // namespace suma::cli
