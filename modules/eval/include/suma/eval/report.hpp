#pragma once
// An EvalReport as a readable table and as JSON (written by hand; numbers with 17 digits, NaN as null).
#include <string>

#include "suma/eval/evaluate.hpp"

namespace suma::eval {

std::string formatTable(const EvalReport& report);
std::string formatJson(const EvalReport& report);

}  // namespace suma::eval
