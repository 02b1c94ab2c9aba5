#pragma once
// --help and --helpshort for people: the tool's own flags first, in titled groups, each with its type and default;
// glog's and gflags' own flags only behind --helpfull. gflags' stock --help lists every linked module (glog's 40
// logging flags first) and its --helpshort matches no module, because the shared flags live in
// tools/run_flags.cc, not in the tool's main file.
#include <string>
#include <vector>

namespace cforb::tools {

// A titled group of flag names, printed in this order.
struct FlagGroup {
  std::string title;
  std::vector<std::string> flags;
};

// The help text: the usage message, then the flags defined under tools/ that no group lists (the tool's own file,
// titled "<file> flags"), then `groups`, then one line pointing at --helpfull for the rest.
std::string ToolHelpText(const std::vector<FlagGroup>& groups);

// gflags::ParseCommandLineFlags, except that --help and --helpshort print ToolHelpText() to stdout and exit 0.
// The other help flags (--helpfull, --helpmatch, --version, ...) keep gflags' behaviour.
void ParseToolFlags(int* argc, char*** argv, const std::vector<FlagGroup>& groups = {});

}  // namespace cforb::tools
