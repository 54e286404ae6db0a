#pragma once
#include <stdexcept>
#include <string>

namespace claydem {
// Input the user can fix (a flag, a case key, a CSV cell): the command line prints the message
// and exits with status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

// A numerical method failed where it should not have (a solver that did not converge): exit 3.
class SolverError : public std::runtime_error {
 public:
  explicit SolverError(const std::string& what) : std::runtime_error(what) {}
};
}  // namespace claydem
