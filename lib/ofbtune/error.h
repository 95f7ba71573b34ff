#pragma once
// Errors of user input (always thrown, with what / where / what is allowed) versus internal
// invariants (assert). Programs map InputError to exit status 2.
#include <stdexcept>
#include <string>

namespace ofbtune {

/// Bad user input: a file, a key, a value or a flag. The message names what is wrong, where it
/// is (file, key, line where known) and what is allowed.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// Throws InputError(message) unless condition holds.
inline void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError(message);
}

/// Formats a double compactly for messages ("0.001", "1e+06", "nan").
std::string FormatNumber(double value);

}  // namespace ofbtune
