#pragma once
// The frame every CFORB tool shares: gflags parsing, no positional arguments, and any exception reported as one
// "error: ..." line with exit status 1 (the project's bad-input rule: InputError messages name the file and line).
#include <cstdio>
#include <exception>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "tools/tool_help.h"

namespace cforb::tools {

// `groups` titles the flags shared from other files for --help (tools/tool_help.h); the tool's own are listed
// first without being named here.
template <typename RunFn>
int ToolMain(int argc, char** argv, const char* usage, const std::vector<FlagGroup>& groups, RunFn run) {
  gflags::SetUsageMessage(usage);
  ParseToolFlags(&argc, &argv, groups);
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  if (argc > 1) {
    std::fprintf(stderr, "error: unexpected argument '%s' (flags are --name=value)\n", argv[1]);
    return 1;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

template <typename RunFn>
int ToolMain(int argc, char** argv, const char* usage, RunFn run) {
  return ToolMain(argc, argv, usage, {}, run);
}

}  // namespace cforb::tools
