#pragma once
// Writing JSON by hand (the project has no JSON library): string literals and numbers.
#include <string>
#include <string_view>

namespace suma {

/// `s` as a JSON string literal (RFC 8259, section 7): in quotes, with `"` and `\` escaped by a
/// backslash and every control character below U+0020 as \u00XX. Other bytes (UTF-8) pass unchanged.
std::string jsonString(std::string_view s);

/// `v` as a JSON number with `significant_digits` (printf %.*g: 17 round-trips every double);
/// NaN and the infinities, which JSON cannot write, as `null`.
std::string jsonNumber(double v, int significant_digits = 17);

}  // namespace suma
