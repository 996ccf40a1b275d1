#include "popslam/core/error.h"

#include <sstream>

namespace popslam {
namespace {
std::string format(const std::string& file, int line, const std::string& message) {
  std::ostringstream os;  // (string += chains trip a GCC 12 -Wrestrict false positive)
  os << file;
  if (line > 0) os << ':' << line;
  if (!file.empty() || line > 0) os << ": ";
  os << message;
  return os.str();
}
}  // namespace

InputError::InputError(std::string file, int line, const std::string& message)
    : Error(format(file, line, message)), file_(std::move(file)), line_(line), message_(message) {}

}  // namespace popslam
