#include "cforb/io/error.h"

namespace cforb {

void ThrowInputError(const std::string& file, int line, const std::string& what) {
  std::string message = file;
  if (line > 0) message += ":" + std::to_string(line);
  message += ": " + what;
  throw InputError(message);
}

}  // namespace cforb
