#pragma once
// Bad input is reported by throwing InputError whose message is one line: "FILE[:LINE]: problem".
// Tools catch it at the top, print "error: <message>" and exit non-zero; estimation code never throws it.
#include <stdexcept>
#include <string>

namespace cforb {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError("file:line: what"); line <= 0 omits the line.
[[noreturn]] void ThrowInputError(const std::string& file, int line, const std::string& what);

}  // namespace cforb
