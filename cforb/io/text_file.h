#pragma once
// Small helpers shared by the text readers: every failure becomes InputError("file:line: problem").
#include <string>
#include <vector>

namespace cforb::io_internal {

struct TextLine {
  int number = 0;    // 1-based line number in the file
  std::string text;  // without the trailing '\n' / '\r'
};

// All lines of the file that are not blank. Throws InputError("path: cannot open ...") when unreadable.
std::vector<TextLine> ReadNonBlankLines(const std::string& path);

// Splits on whitespace and on any of `extra_separators` (e.g. "," for Tsukuba).
std::vector<std::string> SplitTokens(const std::string& text, const std::string& extra_separators = "");

// Splits at every `separator`, keeping empty fields: "a,,b," is {"a", "", "b", ""} (CSV rows, TSV manifests).
std::vector<std::string> SplitFields(const std::string& text, char separator);

// Parses one finite double that uses the whole token; otherwise throws InputError naming file and line.
double ParseFiniteDouble(const std::string& token, const std::string& path, int line);

// Parses exactly `count` finite numbers; a wrong count is reported as "expected N numbers, found M".
std::vector<double> ParseNumbers(const std::vector<std::string>& tokens, size_t count, const std::string& path,
                                 int line);

// Opens `path` for writing or throws InputError("path: cannot open for writing").
void WriteTextFile(const std::string& path, const std::string& contents);

}  // namespace cforb::io_internal
