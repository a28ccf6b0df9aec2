// placeholder: being written (issue 3)
#include <iostream>

#include "commands.hpp"

int suma::cli::cmdEval(const std::vector<std::string>&) {
  std::cerr << "not implemented yet\n";
  return 1;
}
