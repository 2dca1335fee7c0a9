#pragma once
#include <stdexcept>
#include <string>

namespace robomill {

// A mistake in what the user gave us (file, option, value). The CLI prints the message as it is
// and exits with `exit_code`; messages name the file and line where there is one.
class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& message, int exit_code = 2)
      : std::runtime_error(message), exit_code(exit_code) {}
  int exit_code;
};

}  // namespace robomill
