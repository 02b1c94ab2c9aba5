#include "tools/tool_help.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include <gflags/gflags.h>

namespace cforb::tools {
namespace {

constexpr int kWidth = 100;

// Flags defined in tools/ are the tool's; the rest come from linked libraries (glog, gflags itself).
bool IsToolFlag(const gflags::CommandLineFlagInfo& flag) {
  return flag.filename.find("tools/") != std::string::npos;
}

std::string FileStem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

// "  --name=DEFAULT (type)" then the description wrapped and indented.
void AppendFlag(const gflags::CommandLineFlagInfo& flag, std::string* text) {
  std::string value = flag.default_value;
  if (flag.type == "string") {
    value = "\"" + value + "\"";
  } else if (flag.type == "double") {  // gflags prints 0.05 as 0.050000000000000003
    char shortest[32];
    std::snprintf(shortest, sizeof(shortest), "%.15g", std::strtod(value.c_str(), nullptr));
    value = shortest;
  }
  *text += "  --" + flag.name + "=" + value + "  (" + flag.type + ")\n";
  std::istringstream words(flag.description);
  std::string line = "      ";
  for (std::string word; words >> word;) {
    if (line.size() > 6 && line.size() + 1 + word.size() > static_cast<size_t>(kWidth)) {
      *text += line + "\n";
      line = "      ";
    }
    line += (line.size() > 6 ? " " : "") + word;
  }
  if (line.size() > 6) *text += line + "\n";
}

}  // namespace

std::string ToolHelpText(const std::vector<FlagGroup>& groups) {
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);  // sorted by name
  std::map<std::string, gflags::CommandLineFlagInfo> tool_flags;
  for (const auto& flag : all) {
    if (IsToolFlag(flag)) tool_flags[flag.name] = flag;
  }
  std::set<std::string> grouped;
  for (const FlagGroup& group : groups) grouped.insert(group.flags.begin(), group.flags.end());

  std::string text = std::string(gflags::ProgramUsage()) + "\n";
  // The tool's own file first (its flags are what sets it apart), one group per defining file.
  std::map<std::string, std::string> own_by_file;
  for (const auto& [name, flag] : tool_flags) {
    if (grouped.count(name) == 0) AppendFlag(flag, &own_by_file[FileStem(flag.filename)]);
  }
  for (const auto& [file, lines] : own_by_file) text += "\n" + file + " flags:\n" + lines;
  for (const FlagGroup& group : groups) {
    std::string lines;
    for (const std::string& name : group.flags) {
      const auto it = tool_flags.find(name);
      if (it != tool_flags.end()) AppendFlag(it->second, &lines);
    }
    if (!lines.empty()) text += "\n" + group.title + ":\n" + lines;
  }
  text += "\nLogging (glog) and gflags' own flags: --helpfull\n";
  return text;
}

void ParseToolFlags(int* argc, char*** argv, const std::vector<FlagGroup>& groups) {
  gflags::ParseCommandLineNonHelpFlags(argc, argv, true);
  std::string help, helpshort;
  gflags::GetCommandLineOption("help", &help);
  gflags::GetCommandLineOption("helpshort", &helpshort);
  if (help == "true" || helpshort == "true") {
    std::fputs(ToolHelpText(groups).c_str(), stdout);
    std::exit(0);
  }
  gflags::HandleCommandLineHelpFlags();
}

}  // namespace cforb::tools
