#pragma once
// The frame every CFORB tool shares: gflags parsing, no positional arguments, and any exception reported as one
// "error: ..." line with exit status 1 (the project's bad-input rule: InputError messages name the file and line).
#include <cstdio>
#include <exception>

#include <gflags/gflags.h>
#include <glog/logging.h>

namespace cforb::tools {

template <typename RunFn>
int ToolMain(int argc, char** argv, const char* usage, RunFn run) {
  gflags::SetUsageMessage(usage);
  gflags::ParseCommandLineFlags(&argc, &argv, true);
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

}  // namespace cforb::tools
