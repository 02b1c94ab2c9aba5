#include "cforb/io/text_file.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cforb/io/error.h"

namespace cforb::io_internal {

std::vector<TextLine> ReadNonBlankLines(const std::string& path) {
  std::error_code error;
  // An ifstream opens a folder without complaint and then reads nothing, which would read as "empty file".
  if (std::filesystem::is_directory(path, error)) ThrowInputError(path, 0, "is a folder, expected a file");
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::vector<TextLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    while (!text.empty() && (text.back() == '\r' || text.back() == '\n')) text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    lines.push_back({number, text});
  }
  if (in.bad()) ThrowInputError(path, 0, "read error");
  return lines;
}

std::vector<std::string> SplitFields(const std::string& text, char separator) {
  std::vector<std::string> fields;
  size_t begin = 0;
  while (true) {
    const size_t end = text.find(separator, begin);
    fields.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return fields;
    begin = end + 1;
  }
}

std::vector<std::string> SplitTokens(const std::string& text, const std::string& extra_separators) {
  const std::string separators = " \t\r\n" + extra_separators;
  std::vector<std::string> tokens;
  size_t begin = text.find_first_not_of(separators);
  while (begin != std::string::npos) {
    const size_t end = text.find_first_of(separators, begin);
    tokens.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    begin = end == std::string::npos ? end : text.find_first_not_of(separators, end);
  }
  return tokens;
}

double ParseFiniteDouble(const std::string& token, const std::string& path, int line) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (end == begin || *end != '\0') ThrowInputError(path, line, "not a number: '" + token + "'");
  if (!std::isfinite(value)) ThrowInputError(path, line, "not a finite number: '" + token + "'");
  return value;
}

std::vector<double> ParseNumbers(const std::vector<std::string>& tokens, size_t count, const std::string& path,
                                 int line) {
  if (tokens.size() != count) {
    ThrowInputError(path, line,
                    "expected " + std::to_string(count) + " numbers, found " + std::to_string(tokens.size()));
  }
  std::vector<double> values;
  values.reserve(count);
  for (const std::string& token : tokens) values.push_back(ParseFiniteDouble(token, path, line));
  return values;
}

void WriteTextFile(const std::string& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) ThrowInputError(path, 0, std::string("cannot open for writing: ") + std::strerror(errno));
  out << contents;
  out.flush();
  if (!out) ThrowInputError(path, 0, "write failed");
}

}  // namespace cforb::io_internal
