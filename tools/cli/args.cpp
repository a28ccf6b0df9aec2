#include "args.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace suma::cli {

std::optional<double> parseFiniteDouble(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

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

double Args::doubleValue(const std::string& name, double fallback) const {
  const auto v = value(name);
  if (!v) return fallback;
  if (const auto x = parseFiniteDouble(*v)) return *x;
  throw UsageError("option " + name + " expects a number, got '" + *v + "'");
}

std::optional<std::vector<double>> Args::doubleList(const std::string& name, std::size_t count) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  std::vector<double> out;
  for (std::size_t a = 0; a <= v->size();) {
    const std::size_t b = std::min(v->find(',', a), v->size());
    const std::string item = v->substr(a, b - a);
    const auto x = parseFiniteDouble(item);
    if (!x) {
      throw UsageError("option " + name + " expects numbers separated by commas, got '" + item + "' in '" +
                       *v + "'");
    }
    out.push_back(*x);
    a = b + 1;
  }
  if (count > 0 && out.size() != count) {
    throw UsageError("option " + name + " expects " + std::to_string(count) +
                     " numbers separated by commas, got '" + *v + "'");
  }
  return out;
}

}  // namespace suma::cli
