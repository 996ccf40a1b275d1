#pragma once
// Error handling policy (see docs/architecture.md):
//  - broken contracts and bad input throw popslam::Error (with file and line
//    where there is one); only main() turns it into exit code 2;
//  - expected failures ("no ground visible", "tracking lost") are results.
#include <stdexcept>
#include <string>

namespace popslam {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Bad input: a file that is missing, malformed or inconsistent.
/// what() reads "<file>:<line>: <message>" (line omitted when 0).
class InputError : public Error {
 public:
  InputError(std::string file, int line, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  /// The message without "<file>:<line>: " (for a text that names the file already).
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  std::string message_;
};

/// Throws InputError(file, line, message) unless cond holds.
inline void require(bool cond, const std::string& file, int line, const std::string& message) {
  if (!cond) throw InputError(file, line, message);
}

}  // namespace popslam
